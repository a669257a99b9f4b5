"""The vehicle computer's install: the project's default dependencies alone, in a fresh venv, run the flight
executable (``--help`` and a short bench run on python-can's in-process bus) without importing anything of
the simulation, ground-station or field sets, nor our sim, hil or tools packages (duv_native's finder
included: it must not pull them in)."""

from __future__ import annotations

import re
import shutil
import subprocess
import tomllib
import venv
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
#: Never imported by the flight executable: the heavy host-side libraries and our host-side packages.
EXCLUDED = frozenset(
    {
        "scipy",
        "dask",
        "distributed",
        "matplotlib",
        "rerun",
        "gsw",
        "numba",
        "pandas",
        "pyarrow",
        "xarray",
        "netCDF4",
        "gstools",
        "skimage",
        "bokeh",
        "sim",
        "hil",
        "tools",
    }
)
#: Runs the executable in-process, then lists every top-level module it imported (stdlib left out).
DRIVER = """
import runpy, sys
sys.argv = ["firmware_py"] + sys.argv[1:]
code = 0
try:
    runpy.run_module("firmware_py", run_name="__main__", alter_sys=True)
except SystemExit as e:
    code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
tops = sorted({n.split(".")[0] for n in sys.modules} - set(sys.stdlib_module_names))
print("MODULES " + " ".join(tops))
sys.exit(code)
"""


def _norm(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _lock() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "requirements.lock").read_text().splitlines():
        name, _, version = line.strip().partition("==")
        if version:
            pins[_norm(name)] = version
    return pins


def vehicle_requirements() -> list[str]:
    """The default dependencies and everything they need (as installed here), pinned by requirements.lock."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    todo = [Requirement(r).name for r in project["dependencies"]]
    seen: set[str] = set()
    while todo:
        name = _norm(todo.pop())
        if name in seen:
            continue
        seen.add(name)
        for raw in metadata.requires(name) or []:
            req = Requirement(raw)
            if req.marker is None or req.marker.evaluate({"extra": ""}):
                todo.append(req.name)
    pins = _lock()
    missing = sorted(seen - set(pins))
    assert not missing, f"not pinned in requirements.lock: {missing}"
    return sorted(f"{n}=={pins[n]}" for n in seen)


def test_every_extra_and_the_default_set_are_pinned_as_the_lock_pins_them() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    pins = _lock()
    groups = {"default": project["dependencies"], **project["optional-dependencies"]}
    for group, reqs in groups.items():
        for raw in reqs:
            req = Requirement(raw)
            assert str(req.specifier) == f"=={pins[_norm(req.name)]}", (group, raw)
    dev = {Requirement(r).name for r in groups["dev"]}
    for group in ("sim", "gcs", "fields"):
        assert {Requirement(r).name for r in groups[group]} <= dev, group  # make venv installs everything
    vehicle = {_norm(Requirement(r).name) for r in groups["default"]}
    assert not vehicle & {_norm(n) for n in ("scipy", "dask", "matplotlib", "rerun-sdk", "gsw", "numba")}


@pytest.fixture(scope="module")
def vehicle_venv(tmp_path_factory: pytest.TempPathFactory) -> Path:
    base = tmp_path_factory.mktemp("vehicle")
    # the checkout's tracked files only (a build writes build/ and *.egg-info beside its source)
    src = base / "src"
    files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout.split(
        b"\0"
    )
    for f in files:
        if f and (ROOT / f.decode()).is_file():
            (src / f.decode()).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / f.decode(), src / f.decode())
    env_dir = base / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    pip = [str(py), "-m", "pip", "install", "--quiet", "--disable-pip-version-check"]
    subprocess.run([*pip, "--no-deps", *vehicle_requirements()], check=True, timeout=900)
    subprocess.run([*pip, "--no-deps", str(src)], check=True, timeout=900)
    return py


def _modules(stdout: str) -> set[str]:
    line = next(x for x in stdout.splitlines() if x.startswith("MODULES "))
    return set(line.split()[1:])


def test_the_vehicle_set_runs_the_flight_executable_and_imports_nothing_else(
    vehicle_venv: Path, tmp_path: Path
) -> None:
    py = str(vehicle_venv)
    env = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}  # no PYTHONPATH: the installed copy runs
    # the heavy sets really are absent, so an import of one would fail rather than pass unseen
    absent = subprocess.run([py, "-c", "import scipy"], env=env, capture_output=True, cwd=tmp_path)
    assert absent.returncode != 0
    helped = subprocess.run(
        [py, "-c", DRIVER, "--help"], env=env, capture_output=True, text=True, cwd=tmp_path, timeout=120
    )
    assert helped.returncode == 0, helped.stderr
    assert "--mission" in helped.stdout
    assert not _modules(helped.stdout) & EXCLUDED
    mission = str(vehicle_venv.parents[2] / "src" / "missions" / "argo_shallow.toml")
    bench = subprocess.run(
        [
            py,
            "-c",
            DRIVER,
            "--mission",
            mission,
            "--bus",
            "virtual",
            "--duration",
            "2",
            "--mavlink",
            "udpout:127.0.0.1:14997",
            "--log-dir",
            str(tmp_path / "log"),
        ],
        env=env,
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert bench.returncode == 0, bench.stderr
    assert "control ticks" in bench.stderr and (tmp_path / "log" / "onboard.log").is_file()
    used = _modules(bench.stdout)
    assert not used & EXCLUDED, used & EXCLUDED
    assert {"firmware_py", "protocol", "userinput", "duv_native", "can", "cantools", "numpy"} <= used
    # the import trace names no excluded module either (what `python -X importtime` reports)
    trace = subprocess.run(
        [py, "-X", "importtime", "-m", "firmware_py", "--help"], env=env, capture_output=True, text=True
    )
    imported = {ln.split("|")[-1].strip().split(".")[0] for ln in trace.stderr.splitlines()[1:]}
    assert not imported & EXCLUDED
