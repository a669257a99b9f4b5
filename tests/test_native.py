"""The native build (duv_native): it loads when built and fresh, never when stale, and gives the same bits."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from importlib.machinery import EXTENSION_SUFFIXES
from pathlib import Path

import pytest

import duv_native
from duv_native import build as native_build

ROOT = Path(__file__).resolve().parents[1]

_PROBE = (
    "import json, duv_native, firmware_py.core.flight as f, sim.plant as p; "
    "print(json.dumps({'active': duv_native.STATUS.active, 'reason': duv_native.STATUS.reason, "
    "'flight': f.__file__, 'plant': p.__file__}))"
)


def _environ(**env: str) -> dict[str, str]:
    """The caller's environment without its ``DUV_NATIVE`` (the mode is each test's to choose: unset means
    ``auto``; a caller that exports ``DUV_NATIVE=0``, as the project's own commands do, must not turn the
    native tests into tests of the sources), plus ``env``."""
    full = {k: v for k, v in os.environ.items() if k != duv_native.MODE_ENV}
    full.update(env)
    return full


def _python(code: str, **env: str) -> subprocess.CompletedProcess[str]:
    full = _environ(**env)
    return subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, env=full, capture_output=True, text=True, timeout=300
    )


def _probe(**env: str) -> dict[str, object]:
    done = _python(_PROBE, **env)
    assert done.returncode == 0, done.stderr
    result: dict[str, object] = json.loads(done.stdout)
    result["stderr"] = done.stderr
    return result


def _fake_build(tmp_path: Path, *, stale: bool) -> Path:
    """A build directory whose manifest lists firmware_py.core.flight with its true digest or a wrong one."""
    src = ROOT / "firmware_py" / "core" / "flight.py"
    digest = "0" * 64 if stale else duv_native.source_digest(src)
    manifest = {
        "format": duv_native.MANIFEST_FORMAT,
        "cache_tag": sys.implementation.cache_tag,
        "suffix": EXTENSION_SUFFIXES[0],
        "modules": {"firmware_py.core.flight": {"source": str(src), "sha256": digest, "file": "x.so"}},
        "shared": {},
    }
    (tmp_path / duv_native.MANIFEST_NAME).write_text(json.dumps(manifest))
    return tmp_path


def test_built_where_a_compiler_is() -> None:
    """With a C compiler (CI has one), ``make venv``/``make test`` built the native modules and they load."""
    if shutil.which("cc") is None:
        pytest.skip("no C compiler: the Python sources run (docs/hil.md, 'Fourth round')")
    status = _probe()
    assert status["active"] is True, status["reason"]
    assert str(status["flight"]).endswith(".so") and str(status["plant"]).endswith(".so")
    assert str(duv_native.build_dir()) in str(status["flight"])


def test_off_runs_the_sources() -> None:
    status = _probe(DUV_NATIVE="0")
    assert status["active"] is False
    assert status["flight"] == str(ROOT / "firmware_py" / "core" / "flight.py")


def test_a_stale_build_never_loads(tmp_path: Path) -> None:
    build = _fake_build(tmp_path, stale=True)
    status = _probe(DUV_NATIVE_DIR=str(build))
    assert status["active"] is False
    assert status["flight"] == str(ROOT / "firmware_py" / "core" / "flight.py")
    assert str(status["reason"]).startswith("stale: ")
    assert "running the Python sources; the native build is stale" in str(status["stderr"])
    required = _python(_PROBE, DUV_NATIVE="1", DUV_NATIVE_DIR=str(build))
    assert required.returncode == 2
    flight = ROOT / "firmware_py" / "core" / "flight.py"
    assert required.stderr.strip().splitlines() == [
        f"DUV_NATIVE=1: no native build to run: stale: {flight} changed since the build (make native)"
    ]


def test_an_incomplete_build_never_loads(tmp_path: Path) -> None:
    build = _fake_build(tmp_path, stale=False)  # fresh digest, but x.so is not there
    status = _probe(DUV_NATIVE_DIR=str(build))
    assert status["active"] is False
    assert str(status["reason"]).startswith("incomplete: ")


def test_the_callers_duv_native_does_not_choose_the_mode(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The project's commands export DUV_NATIVE=0; the probes must still run in the mode they ask for (here
    the default, auto, which looks at the build and finds it incomplete), not in the caller's."""
    monkeypatch.setenv("DUV_NATIVE", "0")
    status = _probe(DUV_NATIVE_DIR=str(_fake_build(tmp_path, stale=False)))
    assert str(status["reason"]).startswith("incomplete: "), status["reason"]


def test_no_build_with_native_required_is_exit_2(tmp_path: Path) -> None:
    done = _python(_PROBE, DUV_NATIVE="1", DUV_NATIVE_DIR=str(tmp_path / "none"))
    assert done.returncode == 2
    assert done.stderr.strip() == "DUV_NATIVE=1: no native build to run: not built (make native)"
    assert done.stdout == ""


def test_a_bad_mode_is_one_line_and_exit_2() -> None:
    done = _python(_PROBE, DUV_NATIVE="yes")
    assert done.returncode == 2
    assert done.stderr.strip() == "DUV_NATIVE: must be one of auto, 0, 1, not 'yes'"


def test_the_module_list_names_real_sources_and_no_package_init() -> None:
    for src in native_build.MODULES:
        assert (ROOT / src).is_file(), src
        assert not src.endswith("__init__.py"), src
    assert len(set(native_build.MODULES)) == len(native_build.MODULES)


def _fingerprint(target: str, native: str) -> dict[str, object]:
    done = subprocess.run(
        [sys.executable, "-m", "tools.bench.identity", target],
        cwd=ROOT,
        env=_environ(DUV_NATIVE=native),
        capture_output=True,
        text=True,
        timeout=1200,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    result: dict[str, object] = json.loads(done.stdout)
    return result


def _require_native() -> None:
    if not _probe()["active"]:
        pytest.skip("no native build here (no C compiler); test_built_where_a_compiler_is covers CI")


def test_native_and_python_give_the_same_bits_through_bad_frames() -> None:
    """The bus-noise scenario (dropped, corrupt and duplicated frames): every fingerprint field equal."""
    _require_native()
    python = _fingerprint("scenarios/bus_noise.toml", "0")
    native = _fingerprint("scenarios/bus_noise.toml", "1")
    assert native == python
    assert len(python) >= 4  # can.log, onboard.log, summary and the trace columns


@pytest.mark.slow
def test_native_and_python_give_the_same_bits_on_the_paper_mission() -> None:
    _require_native()
    python = _fingerprint("missions/paper_dual_mode.toml", "0")
    native = _fingerprint("missions/paper_dual_mode.toml", "1")
    assert native == python
