"""``python -m duv_native.build``: compile the lockstep's per-step modules with mypyc (``make native``).

The modules (:data:`MODULES`) are the ones every 0.1 s step runs through: the flight software with its
telemetry packer, the CAN frame path (the typed frame codecs protocol/can/codecs_typed.py, transmit, receive
health, sync), the plant's dynamics, RK4 arithmetic, ocean and water sample, actuators, sensors and CAN node,
the harness loop, the in-process bus and CAN log, and the vehicle's MAVLink hook (docs/hil.md, "Fourth
round" and "Fifth round").
mypyc turns type-annotated Python into C with the same semantics (IEEE doubles, CPython's libm; no
fast-math), so a mission gives the same bits either way (tests/test_native.py). The build goes to a fresh
directory that replaces ``<venv>/duv-native/`` only when complete; see :mod:`duv_native` for how it is loaded.

Without a C compiler or mypyc this prints one line and exits 0 (the Python sources run); ``--require``
makes that exit 1. A compile error always exits 1.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import threading
import time
from importlib.machinery import EXTENSION_SUFFIXES
from pathlib import Path
from typing import Any

from duv_native import MANIFEST_FORMAT, MANIFEST_NAME, build_dir, source_digest

ROOT = Path(__file__).resolve().parents[1]

#: Sources compiled, relative to the repository. Package ``__init__`` files stay Python (they import this
#: package's finder); so do modules that read files beside themselves (``__file__``), Protocol classes and
#: sim/ocean_config.py (user input: a compiled constructor would raise TypeError before its ConfigError).
#: What the compiled sources do for mypyc is listed once, in docs/architecture.md, "What the sources do for
#: the build"; slot names are read through duv_native.slots.slot_names.
MODULES: tuple[str, ...] = (
    "firmware_py/can_bus.py",
    "firmware_py/can_node.py",
    "firmware_py/control/_backstepping_gen.py",
    "firmware_py/control/backstepping.py",
    "firmware_py/control/command_filter.py",
    "firmware_py/control/factory.py",
    "firmware_py/control/gains.py",
    "firmware_py/control/glide_backstepping.py",
    "firmware_py/control/model.py",
    "firmware_py/control/pid.py",
    "firmware_py/control/pid_term.py",
    "firmware_py/control/pitch_schedule.py",
    "firmware_py/control/reference.py",
    "firmware_py/control/saturation.py",
    "firmware_py/control/types.py",
    "firmware_py/control/vertical.py",
    "firmware_py/core/actuation.py",
    "firmware_py/core/current_estimate.py",
    "firmware_py/core/estimator.py",
    "firmware_py/core/event_drain.py",
    "firmware_py/core/events.py",
    "firmware_py/core/failsafes.py",
    "firmware_py/core/flight.py",
    "firmware_py/core/inputs.py",
    "firmware_py/core/mission.py",
    "firmware_py/core/modes.py",
    "firmware_py/core/navigation.py",
    "firmware_py/core/onboard_log.py",
    "firmware_py/core/params.py",
    "firmware_py/core/results.py",
    "firmware_py/core/scheduler.py",
    "firmware_py/core/sequencer.py",
    "firmware_py/flight_loop.py",
    "firmware_py/gc_discipline.py",
    "firmware_py/main_loop.py",
    "firmware_py/mavlink/commands.py",
    "firmware_py/mavlink/counters.py",
    "firmware_py/mavlink/endpoint.py",
    "firmware_py/mavlink/fastpack.py",
    "firmware_py/mavlink/log_handler.py",
    "firmware_py/mavlink/parameters.py",
    "firmware_py/mavlink/receiver.py",
    "firmware_py/mavlink/streams.py",
    "firmware_py/mavlink/telemetry.py",
    "firmware_py/safety.py",
    "firmware_py/udp_link.py",
    "protocol/can/codecs_typed.py",
    "protocol/can/crc.py",
    "protocol/can/health.py",
    "protocol/can/status.py",
    "protocol/can/sync.py",
    "protocol/can/tx.py",
    "hil/canlog.py",
    "hil/harness.py",
    "hil/lockstep_bus.py",
    "sim/actuators.py",
    "sim/can_node.py",
    "sim/dynamics.py",
    "sim/ocean.py",
    "sim/ocean_sample.py",
    "sim/plant.py",
    "sim/rigid_body_math.py",
    "sim/sensors.py",
    "sim/truth.py",
    "tools/gcs/lockstep.py",
)


def module_name(source: str) -> str:
    """``firmware_py/control/pid.py`` -> ``firmware_py.control.pid``."""
    return source.removesuffix(".py").replace("/", ".")


def _toolchain_missing() -> str:
    if shutil.which(os.environ.get("CC", "cc")) is None:
        return "no C compiler (cc)"
    try:
        import mypyc.build  # noqa: F401
    except ImportError:
        return "mypyc is not installed (it comes with mypy, in the dev extras)"
    return ""


class _Progress:
    """One line per C file compiled and per library linked: ``[k/n] file (elapsed)``; thread-safe (build_ext
    compiles extensions on ``--jobs`` threads)."""

    def __init__(self, total: int, t0: float) -> None:
        self.total, self.t0, self.done = total, t0, 0
        self._lock = threading.Lock()

    def compiled(self, src: str) -> None:
        with self._lock:
            self.done += 1
            print(
                f"duv-native:   C {self.done}/{self.total}: {Path(src).name} ({self._elapsed()})", flush=True
            )

    def linked(self, output: str) -> None:
        with self._lock:
            print(f"duv-native:   linked {Path(output).name} ({self._elapsed()})", flush=True)

    def _elapsed(self) -> str:
        return f"{time.monotonic() - self.t0:.0f} s"


def _compile(work: Path, jobs: int, t0: float) -> Path:
    """Run mypyc and the C compiler in ``work``; returns the directory holding the extension modules.

    Says what it is doing while it runs (a fresh ``make venv`` spends minutes here): the mypyc phase (type
    check and translation to C, one step), then each C file compiled, k of n, and each library linked."""
    from mypyc.build import mypycify
    from setuptools import Distribution

    print(
        f"duv-native: [1/2] mypyc: type-checking {len(MODULES)} modules and translating them to C ...",
        flush=True,
    )
    exts = mypycify(list(MODULES), opt_level="3", multi_file=True, target_dir=str(work / "c"))
    n_c = sum(len(e.sources) for e in exts)
    print(
        f"duv-native: [2/2] C compiler: {n_c} files into {len(exts)} extension modules, {jobs} at a time "
        f"({time.monotonic() - t0:.0f} s so far)",
        flush=True,
    )
    dist = Distribution({"name": "duv-native", "ext_modules": exts})
    dist.verbose = 0  # distutils' own lines (the full compiler command lines) are noise; errors still print
    cmd = dist.get_command_obj("build_ext")
    cmd.build_lib = str(work / "lib")
    cmd.build_temp = str(work / "tmp")
    cmd.parallel = jobs
    progress = _Progress(n_c, t0)
    build_all = cmd.build_extensions

    def build_extensions() -> None:  # run() has made the compiler by now: report each file it compiles
        compiler = cmd.compiler
        compile_one, link = compiler._compile, compiler.link

        def _compile_one(obj: str, src: str, *args: Any, **kwargs: Any) -> None:
            compile_one(obj, src, *args, **kwargs)
            progress.compiled(src)

        def _link(target_desc: str, objects: Any, output_filename: str, *args: Any, **kwargs: Any) -> None:
            link(target_desc, objects, output_filename, *args, **kwargs)
            progress.linked(output_filename)

        compiler._compile = _compile_one
        compiler.link = _link
        build_all()

    cmd.build_extensions = build_extensions
    dist.run_command("build_ext")
    return work / "lib"


def _extension_of(lib: Path, dotted: str, suffix: str) -> Path:
    return lib.joinpath(*dotted.split(".")).with_name(dotted.rsplit(".", 1)[-1] + suffix)


def build(out: Path, jobs: int) -> dict[str, object]:
    """Compile :data:`MODULES` and install them at ``out`` with their manifest; returns the manifest."""
    t0 = time.monotonic()
    suffix = EXTENSION_SUFFIXES[0]
    out.parent.mkdir(parents=True, exist_ok=True)
    digests = {src: source_digest(ROOT / src) for src in MODULES}  # before: an edit during the build is stale
    with tempfile.TemporaryDirectory(prefix="duv-native-", dir=out.parent) as tmp:
        work = Path(tmp)
        cwd = os.getcwd()
        os.chdir(ROOT)  # mypyc names modules by their paths
        try:
            lib = _compile(work, jobs, t0)
        finally:
            os.chdir(cwd)
        stage = work / "stage"
        stage.mkdir()
        modules: dict[str, dict[str, str]] = {}
        for src in MODULES:
            name = module_name(src)
            so = _extension_of(lib, name, suffix)
            target = name + suffix
            shutil.copy2(so, stage / target)
            modules[name] = {"source": str(ROOT / src), "sha256": digests[src], "file": target}
        shared = {p.name.removesuffix(suffix): p.name for p in lib.glob("*__mypyc" + suffix)}
        if len(shared) != 1:
            raise RuntimeError(f"expected one mypyc shared library in {lib}, found {sorted(shared)}")
        for file in shared.values():
            shutil.copy2(lib / file, stage / file)
        manifest: dict[str, object] = {
            "format": MANIFEST_FORMAT,
            "cache_tag": sys.implementation.cache_tag,
            "suffix": suffix,
            "built_unix_s": round(time.time()),
            "modules": modules,
            "shared": shared,
        }
        (stage / MANIFEST_NAME).write_text(json.dumps(manifest, indent=1) + "\n")
        old = work / "old"
        if out.exists():
            out.rename(old)
        stage.rename(out)
    return manifest


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m duv_native.build", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="build directory (default: <venv>/duv-native)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="parallel C compiles")
    parser.add_argument("--require", action="store_true", help="exit 1 when the toolchain is missing")
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error(f"--jobs: must be >= 1, not {args.jobs}")
    out = args.out if args.out is not None else build_dir()
    missing = _toolchain_missing()
    if missing:
        print(f"duv-native: {missing}; not built, the Python sources will run")
        return 1 if args.require else 0
    t0 = time.monotonic()
    print(
        f"duv-native: compiling {len(MODULES)} modules with mypyc into {out} (a few minutes; "
        f"DUV_NATIVE_DIR or --out chooses the directory) ...",
        flush=True,
    )
    build(out, args.jobs)
    print(f"duv-native: built {len(MODULES)} modules in {time.monotonic() - t0:.0f} s: {out}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
