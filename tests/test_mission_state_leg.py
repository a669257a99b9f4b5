"""DUV_MISSION_STATE.leg_index: the leg flown, beside the id of the mission it indexes (issue 29).

The field is a MAVLink 2 extension (after ``<extensions/>`` in protocol/mavlink/duv.xml), so a reader built
from the older XML keeps decoding the message (same CRC extra, the extra bytes ignored). Decoded here with
modules that pymavlink's mavgen builds from the XML in the test itself, not the committed generated module:
one from duv.xml as it is, one from duv.xml with the extension cut (the older reader). Pins: the vehicle's
frames carry leg_index = the sequencer's leg through a leg change, a new DUV_MISSION_STATE comes with the
leg change (not only at the 0.2 Hz period), the older reader decodes the same frames' ids, and ``duv gcs``'s
station takes the leg and the running id from the message.
"""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

from firmware_py.core.mission import load_mission, mission_to_items, tidy_items
from firmware_py.udp_link import memory_link_pair
from protocol.enums import DuvMode
from protocol.mavlink import codegen
from tests.helpers.mavlink_bench import MISSION, MOD, Bench
from tests.test_mission_protocol import _transfer
from tools.gcs.station import GroundStation


def _mavgen_module(xml_text: str, tmp: Path, name: str) -> ModuleType:
    """pymavlink's mavgen (through codegen's staging of common.xml) run on ``xml_text``; imported fresh."""
    xml = tmp / "duv.xml"
    xml.write_text(xml_text, encoding="utf-8")
    out = tmp / f"{name}.py"
    out.write_text(codegen.generate_text(xml), encoding="utf-8")
    spec = importlib.util.spec_from_file_location(name, out)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def _old_xml(text: str) -> str:
    """duv.xml as it was before the field: DUV_MISSION_STATE without its extensions."""
    block = re.search(r'<message id="58010".*?</message>', text, re.S)
    assert block is not None
    cut = re.sub(r"\s*<extensions/>.*?(?=\s*</message>)", "", block.group(0), flags=re.S)
    assert "leg_index" in block.group(0) and "leg_index" not in cut
    return text.replace(block.group(0), cut)


class _Tap:
    """The ground end of the bench's link, keeping every datagram's bytes for other decoders."""

    def __init__(self, link: Any) -> None:
        self.link = link
        self.raw: list[bytes] = []

    def recv(self) -> bytes | None:
        data = self.link.recv()
        if data is not None:
            self.raw.append(bytes(data))
        return data

    def send(self, data: bytes) -> None:
        self.link.send(data)


def _decode(mod: ModuleType, raw: list[bytes]) -> list[Any]:
    mav = mod.MAVLink(None, 255, 190)
    mav.robust_parsing = True
    out: list[Any] = []
    for data in raw:
        out.extend(m for m in mav.parse_buffer(data) or [] if m.get_type() == "DUV_MISSION_STATE")
    return out


@pytest.fixture(scope="module")
def dialects(tmp_path_factory: pytest.TempPathFactory) -> tuple[ModuleType, ModuleType]:
    text = codegen.DIALECT_XML.read_text(encoding="utf-8")
    new = _mavgen_module(text, tmp_path_factory.mktemp("new"), "duv_mavgen_new")
    old = _mavgen_module(_old_xml(text), tmp_path_factory.mktemp("old"), "duv_mavgen_old")
    return new, old


def test_the_field_is_an_extension_older_readers_share_the_crc(
    dialects: tuple[ModuleType, ModuleType],
) -> None:
    new, old = dialects
    n, o = new.MAVLink_duv_mission_state_message, old.MAVLink_duv_mission_state_message
    assert "leg_index" in n.fieldnames and "leg_index" not in o.fieldnames
    assert n.crc_extra == o.crc_extra  # extensions are outside the CRC extra: old readers accept the frame
    assert n.fieldnames[: len(o.fieldnames)] == o.fieldnames


def test_leg_index_follows_the_leg_and_comes_with_the_change(dialects: tuple[ModuleType, ModuleType]) -> None:
    new, old = dialects
    bench = Bench()
    tap = _Tap(bench.ground.link)
    bench.ground.link = tap  # type: ignore[assignment]
    bench.run(1.0)
    items = tidy_items(mission_to_items(load_mission(MISSION.parent / "current_crossing.toml")))
    assert _transfer(bench, items).result == MOD.MAV_MISSION_ACCEPTED
    bench.fw.command_arm(bench.t_s, force=True)
    bench.ground.command(MOD.MAV_CMD_MISSION_START, 0, 0)
    bench.run(1.0)
    assert bench.mode() is DuvMode.ARGO_DESCENT and bench.fw.sequencer.leg_index == 0
    bench.depth_m = 101.0
    bench.run(6.0)
    bench.depth_m = 0.3
    n_before = len(tap.raw)
    t_change = -1.0
    for _ in range(400):
        msgs = bench.step()
        if t_change < 0 and any(m.get_type() == "MISSION_ITEM_REACHED" for m in msgs):
            t_change = bench.t_s
            break
    assert t_change > 0 and bench.fw.sequencer.leg_index == 1
    after = _decode(new, tap.raw[n_before:])
    assert after and after[-1].leg_index == 1  # in the very step of MISSION_ITEM_REACHED, not 5 s later
    states = _decode(new, tap.raw)
    assert states[0].leg_index == 0 and {m.leg_index for m in states} == {0, 1}
    assert all(m.running_id == bench.fw.mission_id != 0 for m in states[-2:])
    olds = _decode(old, tap.raw)  # the older reader: every frame still decodes, ids equal
    assert [m.running_id for m in olds] == [m.running_id for m in states]
    assert not hasattr(olds[-1], "leg_index")

    # duv gcs's station reads the leg and the mission it belongs to from the message
    vehicle_end, station_end = memory_link_pair()
    station = GroundStation(station_end)
    for data in tap.raw[n_before:]:
        vehicle_end.send(data)
    station.poll()
    assert station.state.leg == 1 and station.state.running_id == bench.fw.mission_id
    assert "leg 2 (item" in station.status_line() and f"of {bench.fw.mission_id:08x}" in station.status_line()
