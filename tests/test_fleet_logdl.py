"""The fleet's live ``--mavlink`` endpoints serve the vehicle's science log (issue 29, item 5's fleet half).

``duv fleet --mavlink`` gave each vehicle's live GroundLink no log source, so LOG_REQUEST_LIST got "no log"
and ``duv gcs log download`` stalled at "0 of 0 bytes" (as ``duv run --mavlink`` did before wave 3). Pins:
a fleet vehicle's live endpoint (tools/run_fleet.DownlinkTap) answers LOG_REQUEST_LIST with one log of the
flash's size, and LOG_REQUEST_DATA with its bytes. Real UDP on 127.0.0.1, pymavlink's common dialect on the
ground side.
"""

from __future__ import annotations

import io
import socket
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from pymavlink.dialects.v20 import common as std

from firmware_py.core.flight import build_flight_software
from firmware_py.core.mission import load_mission
from firmware_py.mavlink.endpoint import StreamRates
from tools.run_fleet import DownlinkTap

MISSION = Path(__file__).resolve().parents[1] / "missions" / "hil_short_argo.toml"


def _harness(flash: bytes) -> Any:
    fw = build_flight_software(load_mission(MISSION), auto_start=False)
    plant = SimpleNamespace(t_s=0.0, truth=SimpleNamespace(at_surface=True))
    return SimpleNamespace(firmware_alive=True, fw=fw, plant=plant, onboard_log=io.BytesIO(flash))


def _until(sock: socket.socket, mav: Any, h: Any, tap: DownlinkTap, kind: str, steps: int = 200) -> Any:
    for _ in range(steps):
        h.plant.t_s += 0.1
        tap(h)
        try:
            while True:
                data, addr = sock.recvfrom(65536)
                _until.addr = addr  # type: ignore[attr-defined]
                for m in mav.parse_buffer(data) or []:
                    if m.get_type() == kind:
                        return m
        except BlockingIOError:
            pass
    raise AssertionError(f"no {kind}")


def test_fleet_vehicle_serves_its_log_over_live_mavlink(tmp_path: Path) -> None:
    flash = bytes(range(256)) * 40  # 10,240 bytes
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.setblocking(False)
    port = sock.getsockname()[1]
    tap = DownlinkTap(tmp_path / "v2.tlog", 2, StreamRates(), live=f"udpout:127.0.0.1:{port}")
    h = _harness(flash)
    mav = std.MAVLink(None, srcSystem=255, srcComponent=190)
    mav.robust_parsing = True
    try:
        hb = _until(sock, mav, h, tap, "HEARTBEAT")
        assert hb.get_srcSystem() == 2
        addr = _until.addr  # type: ignore[attr-defined]
        sock.sendto(bytes(mav.log_request_list_encode(2, 1, 0, 0xFFFF).pack(mav)), addr)
        entry = _until(sock, mav, h, tap, "LOG_ENTRY")
        assert entry.num_logs == 1 and entry.size == len(flash), entry
        sock.sendto(bytes(mav.log_request_data_encode(2, 1, entry.id, 0, 90).pack(mav)), addr)
        data = _until(sock, mav, h, tap, "LOG_DATA")
        assert data.ofs == 0 and bytes(data.data[: data.count]) == flash[: data.count]
    finally:
        sock.close()
        tap.close()
