"""CAN tools: bus budget, candump read/write, `duv can decode`, cantools' own decoder, generated docs."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from protocol.can import CODECS, DBC_PATH, format_candump_line, frames, parse_candump_line
from protocol.can.budget import MAX_LOAD_500K, budget_report, frame_loads, total_bps, worst_case_bits
from protocol.can.docs import BEGIN, END, render_tables, splice, stale_outputs
from tools.cli import main


def test_worst_case_bits_formula() -> None:
    assert worst_case_bits(8) == 135
    assert worst_case_bits(0) == 55
    assert [worst_case_bits(n) for n in range(9)] == [47 + 8 * n + (34 + 8 * n - 1) // 4 for n in range(9)]
    with pytest.raises(ValueError):
        worst_case_bits(9)


def test_nominal_set_stays_below_30_percent_of_500k() -> None:
    loads = frame_loads()
    assert len(loads) == len(CODECS)
    assert all(f.rate_hz > 0 for f in loads)
    total = total_bps(loads)
    assert total / 500_000 < MAX_LOAD_500K
    sync = next(f for f in loads if f.name == "SYNC")
    assert sync.rate_hz == pytest.approx(100.0) and sync.load_bps == pytest.approx(100 * 135)
    report = budget_report()
    assert report["total_bps"] == pytest.approx(total)


def test_budget_cli_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["can", "budget", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert set(report["load"]) == {"500000", "1000000"}
    assert report["load"]["500000"] == pytest.approx(2 * report["load"]["1000000"])
    assert len(report["frames"]) == len(CODECS)


def test_candump_round_trip_and_formats() -> None:
    line = format_candump_line(1700000000.5, "vcan0", 0x123, b"\xde\xad\xbe\xef")
    assert line == "(1700000000.500000) vcan0 123#DEADBEEF"
    assert parse_candump_line(line) == (1700000000.5, "vcan0", 0x123, b"\xde\xad\xbe\xef")
    assert parse_candump_line("(1.0) can0 7FF#") == (1.0, "can0", 0x7FF, b"")
    assert parse_candump_line("(2.0) can0 1234ABCD#01") == (2.0, "can0", 0x1234ABCD, b"\x01")
    assert parse_candump_line("(3.0) can0 123##1AABB") == (3.0, "can0", 0x123, b"\xaa\xbb")
    assert parse_candump_line("  vcan0  202   [3]  01 02 03") == (0.0, "vcan0", 0x202, b"\x01\x02\x03")
    assert parse_candump_line("(4.0)  vcan0  202   [2]  01 02") == (4.0, "vcan0", 0x202, b"\x01\x02")
    for bad in (
        "",
        "garbage",
        "(x) vcan0 123#00",
        "(1.0) vcan0 123#0",
        "(1.0) vcan0 800#00",
        "(1.0) vcan0 12#00",
        "(1.0) vcan0 123#R",
        "vcan0 123 [2] 01",
        "(nan) vcan0 123#00",
        "(1.0) vcan0 123#ZZ",
    ):
        assert parse_candump_line(bad) is None, bad


def _log(tmp_path: Path) -> Path:
    euler = CODECS["AHRS_EULER"]
    shifter = CODECS["SHIFTER_CMD"]
    buf_e = euler.new_buffer()
    vals = euler.new_values()
    vals[frames.AHRS_EULER.PITCH] = -0.35
    euler.encode_into(vals, buf_e)
    lines = [format_candump_line(10.0, "vcan0", euler.frame_id, buf_e)]
    buf_s = shifter.new_buffer()
    shifter.encode_into([0.125, 1.0], buf_s, 2)
    lines.append(format_candump_line(10.1, "vcan0", shifter.frame_id, buf_s))
    lines.append("this is not candump")
    corrupt = bytearray(buf_s)
    corrupt[0] ^= 0x10
    lines.append(format_candump_line(10.2, "vcan0", shifter.frame_id, corrupt))
    path = tmp_path / "can.log"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_duv_can_decode(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _log(tmp_path)
    assert main(["can", "decode", str(path)]) == 0
    captured = capsys.readouterr()
    out = captured.out.splitlines()
    assert len(out) == 3
    assert "AHRS_EULER" in out[0] and "PITCH=-0.35 rad" in out[0] and "[OK]" in out[0]
    assert "SHIFTER_CMD" in out[1] and "TARGET_R_MRX=0.125 m" in out[1] and "counter=2" in out[1]
    assert "[BAD_CRC]" in out[2]
    assert f"{path}:3:" in captured.err and "1 bad lines" in captured.err and "BAD_CRC=1" in captured.err


def test_duv_can_decode_missing_file_is_one_line_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["can", "decode", "/no/such/can.log"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "/no/such/can.log" in err


def test_cantools_cli_decodes_our_logs(tmp_path: Path) -> None:
    path = _log(tmp_path)
    lines = [ln for ln in path.read_text().splitlines() if ln.startswith("(")]
    result = subprocess.run(
        [sys.executable, "-m", "cantools", "decode", "--single-line", str(DBC_PATH)],
        input="\n".join(lines) + "\n",
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    out = result.stdout.splitlines()
    assert "AHRS_EULER(" in out[0] and "STATUS: OK" in out[0]
    pitch = re.search(r"PITCH: (\S+) rad", out[0])
    assert pitch is not None and float(pitch.group(1)) == pytest.approx(-0.35, abs=1e-9)
    assert "SHIFTER_CMD(" in out[1] and "TARGET_R_MRX: 0.125 m" in out[1] and "COUNTER: 2" in out[1]
    assert "ENABLE: ENABLED" in out[1]


def test_generated_docs_and_frames_module_are_current() -> None:
    assert stale_outputs() == []


def test_splice_only_rewrites_between_markers() -> None:
    doc = f"# T\nprose\n{BEGIN}\nold\n{END}\n\n## MAVLink\nother part\n"
    new = splice(doc, "NEW\n")
    assert new == f"# T\nprose\n{BEGIN}\nNEW\n{END}\n\n## MAVLink\nother part\n"
    assert "0x202 AHRS_EULER" in render_tables()
    with pytest.raises(ValueError):
        splice("no markers", "x")


def test_docs_keep_the_mavlink_heading() -> None:
    doc = (Path(__file__).resolve().parent.parent / "docs" / "protocol.md").read_text()
    assert doc.index(END) < doc.index("## MAVLink")
