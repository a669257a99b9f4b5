"""``duv mavlink regen --check`` / ``keygen`` and the MAVLink benchmark's figures."""

from __future__ import annotations

import stat
from pathlib import Path

import pytest

from protocol.mavlink.signing import load_key
from tools.cli import main


def test_regen_check_passes_on_the_committed_module(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["mavlink", "regen", "--check"]) == 0
    assert "up to date" in capsys.readouterr().out


def test_keygen_writes_a_loadable_key_and_refuses_to_overwrite(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "gcs.key"
    assert main(["mavlink", "keygen", str(path)]) == 0
    key = load_key(path)
    assert len(key) == 32 and stat.S_IMODE(path.stat().st_mode) == 0o600
    capsys.readouterr()
    assert main(["mavlink", "keygen", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(f"duv: error: {path}: field 'key'")
    assert load_key(path) == key
    assert main(["mavlink", "keygen", str(path), "--force"]) == 0
    assert load_key(path) != key


def test_mavlink_without_action_is_a_usage_error() -> None:
    with pytest.raises(SystemExit) as exc:
        main(["mavlink"])
    assert exc.value.code == 2


def test_bench_reports_every_figure() -> None:
    from tools.bench.mavlink_bench import run

    figures = run(quick=True)
    names = {
        "mavlink_pack_us",
        "mavlink_parse_us",
        "mavlink_ctd_pack_us",
        "mavlink_ctd_parse_us",
        "mavlink_pack_signed_us",
        "mavlink_parse_signed_us",
    }
    assert set(figures) == names
    assert all(v > 0.0 for v in figures.values())
