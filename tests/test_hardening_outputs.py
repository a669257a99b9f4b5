"""Outputs are never destructive (issue 27, item 1): the attacks a mistyped ``--out`` made, as tests.

``--out ..`` from a run folder deleted the parent; ``--out FILE`` flew the whole mission and then raised; a
SIGTERM or SIGKILL left the hidden staging folder behind. The rule (tools/output_dir.py): only an empty
directory or one carrying our ``.duv-output`` marker is replaced, anything else is exit 2 with one line
before any work; staging folders go on SIGTERM/SIGINT and, after a SIGKILL, at the next run in that folder.
Most tests replace the flight with a stub that records it was called: the check must come before it.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from tools.cli import main

ROOT = Path(__file__).resolve().parents[1]
SHORT = str(ROOT / "missions" / "hil_short_argo.toml")
MARKER = ".duv-output"


class _Flight:
    """Stands in for ``tools.run_mission._run_into``: writes one file and returns a passing summary."""

    def __init__(self) -> None:
        self.calls = 0
        self.during: Any = None  # optional hook run inside the "flight"

    def __call__(self, mission: Any, mission_path: str, tmp: Path, **kw: Any) -> dict[str, Any]:
        self.calls += 1
        (tmp / "summary.json").write_text(json.dumps({"call": self.calls}))
        if self.during is not None:
            self.during()
        return {"checks": {}, "result": "pass", "sim_time_s": 1.0, "wall_time_s": 0.0, "rtf": 1.0}


@pytest.fixture
def flight(monkeypatch: pytest.MonkeyPatch) -> _Flight:
    import tools.run_mission

    stub = _Flight()
    monkeypatch.setattr(tools.run_mission, "_run_into", stub)
    return stub


def _tree(d: Path) -> dict[str, str]:
    return {str(p.relative_to(d)): (p.read_text() if p.is_file() else "") for p in sorted(d.rglob("*"))}


def _one_line_error(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("duv: error: --out"), err
    return err


def test_out_dot_dot_from_a_subfolder_does_not_delete_the_parent(
    tmp_path: Path, flight: _Flight, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "thesis.tex").write_text("years of work")
    sub = tmp_path / "runs"
    sub.mkdir()
    monkeypatch.chdir(sub)
    before = _tree(tmp_path)
    assert main(["run", SHORT, "--out", "../", "--quiet"]) == 2
    assert flight.calls == 0, "the check must come before the flight"
    assert _tree(tmp_path) == before
    _one_line_error(capsys)


def test_out_naming_a_foreign_directory_is_exit_2_before_the_run(
    tmp_path: Path, flight: _Flight, capsys: pytest.CaptureFixture[str]
) -> None:
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    assert main(["run", SHORT, "--out", str(mine), "--quiet"]) == 2
    assert flight.calls == 0 and _tree(mine) == {"notes.txt": "keep"}
    assert "not a duv output" in _one_line_error(capsys)


@pytest.mark.parametrize("name", ["a" * 230, "x/" + "b" * 300 + "/y", "\u00e9" * 120])
def test_out_with_a_name_too_long_for_the_file_system_is_exit_2_before_the_run(
    tmp_path: Path,
    flight: _Flight,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    name: str,
) -> None:
    """Found by ``duv fuzz paths`` on main: a 256-byte name ended the run in ENAMETOOLONG (a traceback).

    The staging folder decorates the name, so a name that fits on its own (230 bytes) is refused too."""
    monkeypatch.chdir(tmp_path)
    assert main(["run", SHORT, "--out", name, "--quiet"]) == 2
    assert flight.calls == 0 and list(tmp_path.iterdir()) == []
    assert "name longer than" in _one_line_error(capsys)


@pytest.mark.parametrize("kind", ["file", "under_a_file", "link_to_file", "dangling_link", "link_to_foreign"])
def test_out_naming_a_file_or_a_bad_link_is_exit_2_before_the_run(
    tmp_path: Path, flight: _Flight, kind: str, capsys: pytest.CaptureFixture[str]
) -> None:
    f = tmp_path / "data.csv"
    f.write_text("1,2,3\n")
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "x").write_text("x")
    out = {
        "file": f,
        "under_a_file": f / "run",
        "link_to_file": tmp_path / "l1",
        "dangling_link": tmp_path / "l2",
        "link_to_foreign": tmp_path / "l3",
    }[kind]
    if kind == "link_to_file":
        out.symlink_to(f)
    elif kind == "dangling_link":
        out.symlink_to(tmp_path / "nowhere")
    elif kind == "link_to_foreign":
        out.symlink_to(foreign)
    before = _tree(tmp_path)
    assert main(["run", SHORT, "--out", str(out), "--quiet"]) == 2
    assert flight.calls == 0
    assert _tree(tmp_path) == before
    _one_line_error(capsys)


def test_a_previous_output_of_ours_is_replaced_and_an_empty_directory_used(
    tmp_path: Path, flight: _Flight
) -> None:
    out = tmp_path / "empty"
    out.mkdir()
    assert main(["run", SHORT, "--out", str(out), "--quiet"]) == 0
    rec = json.loads((out / MARKER).read_text())
    assert rec["staging"] is False and rec["pid"] == os.getpid() and "command" in rec and "version" in rec
    (out / "stale.txt").write_text("from the first run")
    assert main(["run", SHORT, "--out", str(out), "--quiet"]) == 0
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "summary.json"]
    assert json.loads((out / "summary.json").read_text()) == {"call": 2}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty"]  # no staging or aside folder left


def test_a_link_to_an_output_of_ours_is_replaced_in_place_and_the_link_kept(
    tmp_path: Path, flight: _Flight
) -> None:
    real = tmp_path / "real"
    assert main(["run", SHORT, "--out", str(real), "--quiet"]) == 0
    link = tmp_path / "link"
    link.symlink_to(real)
    assert main(["run", SHORT, "--out", str(link), "--quiet"]) == 0
    assert link.is_symlink() and json.loads((real / "summary.json").read_text()) == {"call": 2}


def test_replacing_an_output_never_follows_a_link_inside_it(tmp_path: Path, flight: _Flight) -> None:
    out = tmp_path / "run"
    assert main(["run", SHORT, "--out", str(out), "--quiet"]) == 0
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "precious").write_text("p")
    (out / "link").symlink_to(elsewhere, target_is_directory=True)
    assert main(["run", SHORT, "--out", str(out), "--quiet"]) == 0
    assert (elsewhere / "precious").read_text() == "p"


def test_the_marker_is_checked_again_before_removal(
    tmp_path: Path, flight: _Flight, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    assert main(["run", SHORT, "--out", str(out), "--quiet"]) == 0

    def user_reuses_the_folder() -> None:  # during the run, the folder stops being ours
        (out / MARKER).unlink()
        (out / "mine.txt").write_text("keep")

    flight.during = user_reuses_the_folder
    assert main(["run", SHORT, "--out", str(out), "--quiet"]) == 2
    assert (out / "mine.txt").read_text() == "keep"
    kept = [p for p in tmp_path.iterdir() if p.name.startswith("run.new-")]
    assert len(kept) == 1 and (kept[0] / "summary.json").exists()
    assert "the new one is in" in capsys.readouterr().err


def _wait_for(pred: Any, timeout_s: float, proc: subprocess.Popen[bytes] | None = None) -> Any:
    """Poll ``pred`` until it returns something truthy (bounded; fails if the process exits first)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        got = pred()
        if got:
            return got
        if proc is not None and proc.poll() is not None:
            pytest.fail(f"the process exited early (code {proc.returncode})")
        time.sleep(0.05)  # polling interval of a wait loop, not logic
    pytest.fail("timed out waiting")


def _staging(parent: Path, name: str) -> list[Path]:
    return [p for p in parent.iterdir() if p.name.startswith(f".{name}.")]


def _env() -> dict[str, str]:
    return {**os.environ, "DUV_NATIVE": "0", "PYTHONPATH": str(ROOT)}


def test_sigterm_during_a_run_removes_the_staging_folder(tmp_path: Path) -> None:
    out = tmp_path / "run"
    argv = [sys.executable, "-m", "tools", "run", str(ROOT / "missions" / "paper_dual_mode.toml")]
    proc = subprocess.Popen(
        [*argv, "--out", str(out), "--quiet", "--station", "inline"],
        cwd=ROOT,
        env=_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    try:
        # the staging folder exists and the flight has started writing into it
        flying = lambda: [p for s in _staging(tmp_path, "run") for p in s.iterdir() if p.name != MARKER]  # noqa: E731
        _wait_for(flying, 120.0, proc)
        proc.send_signal(signal.SIGTERM)
        code = proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert code == 128 + signal.SIGTERM
    assert list(tmp_path.iterdir()) == [], "a SIGTERM left the staging folder behind"


_HOLD = """
import sys, threading
from pathlib import Path
from tools.staged_dir import staged_dir
with staged_dir(Path(sys.argv[1])) as tmp:
    (tmp / "started").write_text("1")
    threading.Event().wait(120)
"""


def test_a_staging_folder_left_by_sigkill_is_removed_at_the_next_run(tmp_path: Path, flight: _Flight) -> None:
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-c", _HOLD, str(out)], cwd=ROOT, env=_env())
    try:
        _wait_for(lambda: [s for s in _staging(tmp_path, "run") if (s / "started").exists()], 60.0, proc)
        proc.kill()
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert len(_staging(tmp_path, "run")) == 1  # SIGKILL cannot be caught: the folder stays for now
    foreign = tmp_path / ".run.staging-notours"  # looks like one, carries no marker: never removed
    foreign.mkdir()
    assert main(["run", SHORT, "--out", str(out), "--quiet"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [".run.staging-notours", "run"]


def test_a_staging_folder_whose_owner_still_runs_is_kept(tmp_path: Path, flight: _Flight) -> None:
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-c", _HOLD, str(out)], cwd=ROOT, env=_env())
    try:
        _wait_for(lambda: [s for s in _staging(tmp_path, "run") if (s / "started").exists()], 60.0, proc)
        other = tmp_path / "other"
        assert main(["run", SHORT, "--out", str(other), "--quiet"]) == 0
        assert len(_staging(tmp_path, "run")) == 1  # another run in the folder leaves a live one alone
    finally:
        proc.kill()
        proc.wait(timeout=30)


# ------------------------------------------------------------------ the same rule for every writer


def _foreign(tmp_path: Path) -> Path:
    d = tmp_path / "foreign"
    d.mkdir()
    (d / "keep.txt").write_text("keep")
    return d


def test_fleet_refuses_a_foreign_out_before_any_vehicle_flies(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import tools.run_fleet

    def no_flight(job: Any) -> Any:
        raise AssertionError("a vehicle flew before --out was checked")

    monkeypatch.setattr(tools.run_fleet, "_run_vehicle_job", no_flight)
    d = _foreign(tmp_path)
    fleet = str(ROOT / "missions" / "network_trial_short.toml")
    assert main(["fleet", fleet, "--out", str(d), "--workers", "1", "--quiet"]) == 2
    assert _tree(d) == {"keep.txt": "keep"}
    _one_line_error(capsys)


def test_campaign_refuses_a_foreign_out_and_leaves_it_untouched(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import tools.campaign.runner

    def no_cluster(*a: Any, **k: Any) -> Any:
        raise AssertionError("cases ran before --out was checked")

    monkeypatch.setattr(tools.campaign.runner, "dask_client", no_cluster)
    d = _foreign(tmp_path)
    assert main(["campaign", str(ROOT / "campaigns" / "ci.toml"), "--out", str(d), "--quiet"]) == 2
    assert _tree(d) == {"keep.txt": "keep"}
    _one_line_error(capsys)


def test_argo_dive_refuses_a_foreign_out_and_leaves_it_untouched(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    d = _foreign(tmp_path)
    assert main(["sim", "argo-dive", "--out", str(d), "--depth", "10"]) == 2
    assert _tree(d) == {"keep.txt": "keep"}
    _one_line_error(capsys)
    out = tmp_path / "dive"
    assert main(["sim", "argo-dive", "--out", str(out), "--depth", "10"]) == 0
    assert (out / MARKER).is_file() and (out / "summary.json").is_file()


def test_fields_refuses_a_foreign_out_and_its_own_run_dir(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import tools.fields.pipeline
    from tools.fields.samples import CTD_COLUMNS, write_ctd_csv
    from tools.fields.synthetic import synthetic_samples

    def no_kriging(*a: Any, **k: Any) -> Any:
        raise AssertionError("the kriging ran before --out was checked")

    monkeypatch.setattr(tools.fields.pipeline, "reconstruct", no_kriging)
    run = tmp_path / "run"
    run.mkdir()
    s = synthetic_samples(seed=0)
    write_ctd_csv(run / "ctd.csv", {c: getattr(s, c) for c in CTD_COLUMNS})
    (run / "fleet.json").write_text(json.dumps({"seed": 0}))
    d = _foreign(tmp_path)
    for out in (d, run, tmp_path):  # a foreign folder; the run itself (its inputs); a folder holding it
        before = _tree(tmp_path)
        assert main(["fields", str(run), "--out", str(out)]) == 2
        assert _tree(tmp_path) == before
        _one_line_error(capsys)


def test_bench_history_naming_a_directory_is_exit_2_before_the_benchmarks(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import tools.bench

    timed: list[bool] = []

    def one_group(quick: bool) -> dict[str, float]:
        timed.append(quick)
        return {"x_s": 1.0}

    monkeypatch.setattr(tools.bench, "available", lambda: {"x": one_group})
    assert main(["bench", "--quick", "--history", str(tmp_path)]) == 2
    assert timed == [] and list(tmp_path.iterdir()) == []
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--history" in err
