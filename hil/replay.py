"""Replay: feed a run's logged plant and safety frames to a fresh firmware and compare its commands.

A regression tool for firmware changes: with the firmware unchanged and the lockstep deterministic, the
replayed firmware sends exactly the frames the log holds, in the same order. Anything else is a behaviour
change (or a non-deterministic firmware), and the first difference is reported with its time. A log that
holds no firmware frame (empty, garbage, another tool's text) proves nothing: it is a one-line ConfigError,
never "identical".
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from firmware_py.can_node import FirmwareCanNode
from firmware_py.core.flight import build_flight_software
from firmware_py.core.mission import load_mission
from protocol.can import BY_ID, CODECS
from protocol.can import frames as F  # noqa: N812 - F.<FRAME>.<SIGNAL> reads like the DBC
from protocol.can.candump import parse_candump_line
from protocol.enums import NodeId
from userinput.errors import ConfigError


@dataclass
class ReplayResult:
    """What the replay found."""

    frames_in: int = 0  # frames fed to the firmware
    expected: int = 0  # firmware frames in the log
    produced: int = 0  # firmware frames the replay produced
    matched: int = 0  # leading frames identical in id and payload
    bad_lines: int = 0
    first_mismatch: str = ""

    @property
    def identical(self) -> bool:
        """True when the replayed firmware sent exactly the logged frames."""
        return not self.first_mismatch and self.expected == self.produced == self.matched


_STEP_DONE = CODECS["STEP_DONE"]
_NODE_BYTE = _STEP_DONE.signals[F.STEP_DONE.NODE].start_byte


def _is_firmware_frame(frame_id: int, data: bytes) -> bool:
    codec = BY_ID.get(frame_id)
    if codec is _STEP_DONE:  # both the firmware and the safety node answer SYNC; NODE tells them apart
        return len(data) == codec.length and data[_NODE_BYTE] == NodeId.FIRMWARE
    return codec is not None and "FIRMWARE" in codec.senders


def replay(log_path: Path, mission_path: str) -> ReplayResult:
    """Replay ``log_path`` (candump text) against a fresh firmware flying ``mission_path``."""
    if not log_path.is_file():
        raise ConfigError(str(log_path), "-", "no such CAN log")
    mission = load_mission(mission_path)
    produced: list[tuple[int, bytes, float]] = []
    node: FirmwareCanNode | None = None
    t_now = 0.0

    def send(frame_id: int, data: bytearray) -> None:
        produced.append((frame_id, bytes(data), t_now))

    node = FirmwareCanNode(build_flight_software(mission), send)
    expected: list[tuple[int, bytes, float]] = []
    result = ReplayResult()
    with open(log_path, encoding="ascii", errors="replace") as fh:
        for line in fh:
            parsed = parse_candump_line(line.strip())
            if parsed is None:
                if line.strip():
                    result.bad_lines += 1
                continue
            t_now, _, frame_id, data = parsed
            if _is_firmware_frame(frame_id, data):
                expected.append((frame_id, data, t_now))
                continue
            result.frames_in += 1
            node.handle(frame_id, data)
    result.expected = len(expected)
    result.produced = len(produced)
    if result.expected == 0:  # nothing to compare: "identical" would be a vacuous pass
        raise ConfigError(
            str(log_path),
            "firmware frames",
            f"none found ({result.frames_in} other frames, {result.bad_lines} unreadable lines): "
            "not the can.log of a run",
        )
    for (eid, edata, et), (pid, pdata, _) in zip(expected, produced, strict=False):
        if eid != pid or edata != pdata:
            name = BY_ID[eid].name if eid in BY_ID else hex(eid)
            got = f"{pid:03X}#{pdata.hex().upper()}"
            result.first_mismatch = f"t = {et:.1f} s: log has {name} {edata.hex().upper()}, replay sent {got}"
            break
        result.matched += 1
    if not result.first_mismatch and result.expected != result.produced:
        result.first_mismatch = (
            f"log has {result.expected} firmware frames, the replay sent {result.produced}"
        )
    return result
