"""The plant's CAN nodes: the simulated actuators and sensors as the firmware sees them on the bus.

One object speaks for every plant node (buoyancy engine, mass shifter/rotator, depth sensor, AHRS, CTD,
GPS, power, leak detector) and for the lockstep clock: :meth:`publish` sends the sensor frames whose samples
are fresh this step, the node heartbeats that are due, then SYNC; :meth:`handle` takes actuator commands
(targets), drop-weight releases and STEP_DONE answers. Frames go out through an injected
``send(frame_id, data)``, so the same node runs on the in-process bus and on SocketCAN. Wire input never
raises: the protocol CanReceiver counts rejects.

A jammed actuator does not know it is jammed: its status frames keep reporting the (unmoving) position with no
fault flag, and the firmware must notice commanded motion without feedback, as it would on the vehicle.

Mixed bench (docs/hil.md, "Mixed bench"): ``real`` names plant nodes that are real hardware on the bus
(:data:`PLANT_NODES`). The plant sends none of a real node's frames (one sender per frame id) and takes
the real actuators' feedback from their status frames: a real buoyancy engine's BUOYANCY_STATUS oil volume
sets the simulated hull's ballast, its DROP_WEIGHT_STATUS the release; a real MASS node's MASS_STATUS the
moving mass.
A real sensor measures the bench, not the simulated vehicle, so it only stops the plant sending that frame.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from protocol.can import CODECS
from protocol.can import frames as F  # noqa: N812 - F.<FRAME>.<SIGNAL> reads like the DBC
from protocol.can.codec import DROP_WEIGHT_ARM_KEY
from protocol.can.health import CanReceiver
from protocol.can.status import accepted
from protocol.can.tx import SendFn, TxFrame
from protocol.enums import NodeId
from sim.plant import Plant
from sim.sensors import (
    SENSOR_ACTUATORS,
    SENSOR_AHRS,
    SENSOR_CTD,
    SENSOR_GPS,
    SENSOR_LEAK,
    SENSOR_POWER,
    SENSOR_PRESSURE,
    SensorSuite,
)
from userinput.errors import ConfigError

_TWO_PI = 2.0 * math.pi
#: Plant nodes that send a 1 Hz NODE_HB_<name> heartbeat.
_HEARTBEAT_NODES = ("BUOYANCY", "MASS", "DEPTH", "AHRS", "CTD", "GPS", "POWER", "PLANT_CLOCK")

#: The plant's nodes a real one may replace, and the frames each sends (its DBC sender's, checked by
#: tests/test_mixed_bench.py against cantools' reading of protocol/duv.dbc). LEAK is the leak detector: the
#: DBC names the safety node its sender (the detector is wired to it), the plant stands in for that wiring.
#: PLANT_CLOCK (SYNC) is always the plant's: it owns simulated time.
PLANT_NODES: dict[str, tuple[str, ...]] = {
    "BUOYANCY": ("BUOYANCY_STATUS", "DROP_WEIGHT_STATUS", "NODE_HB_BUOYANCY"),
    "MASS": ("MASS_STATUS", "NODE_HB_MASS"),
    "DEPTH": ("DEPTH", "NODE_HB_DEPTH"),
    "AHRS": ("AHRS_QUAT", "AHRS_EULER", "AHRS_RATES", "NODE_HB_AHRS"),
    "CTD": ("CTD", "NODE_HB_CTD"),
    "GPS": ("GPS_POS", "GPS_STATUS", "NODE_HB_GPS"),
    "POWER": ("POWER", "NODE_HB_POWER"),
    "LEAK": ("LEAK",),
}
#: Names a bench engineer may reach for that are part of another node (why, in the error).
_PART_OF: dict[str, str] = {
    "SHIFTER": "MASS (MASS_STATUS carries the shifter and the rotator)",
    "ROTATOR": "MASS (MASS_STATUS carries the shifter and the rotator)",
    "DROP_WEIGHT": "BUOYANCY (the buoyancy-engine node hosts the release and sends DROP_WEIGHT_STATUS)",
    "PRESSURE": "DEPTH",
}


def real_nodes(simulate: str | None, real: str | None, source: str = "--simulate") -> frozenset[str]:
    """The real nodes from ``--simulate NODES`` or ``--real NODES`` (comma-separated, any case).

    ``--simulate`` names what the plant simulates (every other node is real); ``--real`` names what is real.
    Neither: every node simulated. A ConfigError names a bad node and the allowed list.
    """
    if simulate is not None and real is not None:
        raise ConfigError("--simulate/--real", f"{simulate} / {real}", "give one of them, not both")
    if simulate is None and real is None:
        return frozenset()
    text = simulate if simulate is not None else real
    assert text is not None
    flag = "--simulate" if simulate is not None else "--real"
    names: set[str] = set()
    for part in text.split(","):
        name = part.strip().upper().replace("-", "_")
        if not name:
            continue
        if name in _PART_OF:
            raise ConfigError(flag, part.strip(), f"is part of node {_PART_OF[name]}: name that node")
        if name not in PLANT_NODES:
            allowed = ", ".join(n.lower() for n in PLANT_NODES)
            raise ConfigError(flag, part.strip(), f"must be a plant node: {allowed}")
        names.add(name)
    if not names:
        raise ConfigError(flag, text, "name at least one node: " + ", ".join(n.lower() for n in PLANT_NODES))
    if simulate is not None:
        return frozenset(PLANT_NODES) - names
    return frozenset(names)


class PlantCanNode:
    """Bridges a :class:`~sim.plant.Plant` and its :class:`~sim.sensors.SensorSuite` to CAN frames."""

    def __init__(
        self,
        plant: Plant,
        sensors: SensorSuite,
        send: SendFn,
        *,
        heartbeat_s: float = 1.0,
        real: Iterable[str] = (),
    ) -> None:
        self.plant = plant
        self.sensors = sensors
        self.heartbeat_s = heartbeat_s
        self._t_next_hb = 0.0
        #: Plant nodes that are real hardware on the bus (see the module docstring).
        self.real: frozenset[str] = frozenset(real)
        unknown = sorted(self.real - set(PLANT_NODES))
        if unknown:
            raise ConfigError("real nodes", ",".join(unknown), "must be among " + ", ".join(PLANT_NODES))
        self._sim_buoyancy = "BUOYANCY" not in self.real
        self._sim_mass = "MASS" not in self.real
        # the sensor samples whose frames the plant sends (a real sensor sends its own)
        mask = ~0
        for node, bit in (
            ("DEPTH", SENSOR_PRESSURE),
            ("AHRS", SENSOR_AHRS),
            ("CTD", SENSOR_CTD),
            ("GPS", SENSOR_GPS),
            ("POWER", SENSOR_POWER),
            ("LEAK", SENSOR_LEAK),
        ):
            if node in self.real:
                mask &= ~bit
        if not self._sim_buoyancy and not self._sim_mass:
            mask &= ~SENSOR_ACTUATORS
        self._sim_mask = mask
        self.tx = {
            name: TxFrame(name, send)
            for name in (
                "DEPTH",
                "AHRS_QUAT",
                "AHRS_EULER",
                "AHRS_RATES",
                "CTD",
                "GPS_POS",
                "GPS_STATUS",
                "POWER",
                "LEAK",
                "BUOYANCY_STATUS",
                "MASS_STATUS",
                "DROP_WEIGHT_STATUS",
                "SYNC",
                *(f"NODE_HB_{n}" for n in _HEARTBEAT_NODES),
            )
        }
        hb_nodes = tuple(n for n in _HEARTBEAT_NODES if n not in self.real)
        self._hb = tuple(self.tx[f"NODE_HB_{n}"] for n in hb_nodes)
        self._hb_ids = tuple(float(NodeId[n]) for n in hb_nodes)
        # a real actuator's status frames are the plant's input (its feedback drives the simulated hull)
        feedback: tuple[str, ...] = ()
        if not self._sim_buoyancy:
            feedback += ("BUOYANCY_STATUS", "DROP_WEIGHT_STATUS")
        if not self._sim_mass:
            feedback += ("MASS_STATUS",)
        self.rx = CanReceiver(
            (
                "BUOYANCY_CMD",
                "SHIFTER_CMD",
                "ROTATOR_CMD",
                "DROP_WEIGHT_CMD",
                "SAFETY_DROP_WEIGHT_CMD",
                "STEP_DONE",
                "FW_HEARTBEAT",
                *feedback,
            )
        )
        self._cmd_mb = self.rx.values["BUOYANCY_CMD"]
        self._cmd_sh = self.rx.values["SHIFTER_CMD"]
        self._cmd_rot = self.rx.values["ROTATOR_CMD"]
        self._done = self.rx.values["STEP_DONE"]
        self._id_cmd_mb = CODECS["BUOYANCY_CMD"].frame_id
        self._id_cmd_sh = CODECS["SHIFTER_CMD"].frame_id
        self._id_cmd_rot = CODECS["ROTATOR_CMD"].frame_id
        self._id_dw = CODECS["DROP_WEIGHT_CMD"].frame_id
        self._id_sdw = CODECS["SAFETY_DROP_WEIGHT_CMD"].frame_id
        self._id_done = CODECS["STEP_DONE"].frame_id
        self._id_fw_hb = CODECS["FW_HEARTBEAT"].frame_id
        self._id_st_mb = CODECS["BUOYANCY_STATUS"].frame_id
        self._id_st_dw = CODECS["DROP_WEIGHT_STATUS"].frame_id
        self._id_st_mass = CODECS["MASS_STATUS"].frame_id
        #: Status frames taken from real nodes (accepted by the CanReceiver and applied to the plant).
        self.feedback_applied = 0
        #: The firmware's mode as its heartbeat reports it (-1 before the first).
        self.fw_mode = -1
        #: Last step answered by the firmware and by the safety node (-1: none yet).
        self.fw_done_step = -1
        self.safety_done_step = -1
        #: Who released the drop weight (NodeId value; 0: still held).
        self.drop_weight_source = 0
        self.commands_applied = 0
        # Targets the actuators track; start at the actuators' own positions (nothing moves before a command).
        t = plant.truth
        self.target_m_b_kg = t.m_b_kg
        self.target_r_mrx_m = t.r_mrx_m
        self.target_gamma_rad = t.gamma_rad
        plant.buoyancy.external = not self._sim_buoyancy
        plant.shifter.external = not self._sim_mass
        plant.rotator.external = not self._sim_mass

    # ------------------------------------------------------------------ outgoing
    def publish(self, step: int, fresh: int) -> None:
        """Send frames of samples fresh this step (``fresh``: SensorSuite bitmask), heartbeats, then SYNC."""
        r = self.sensors.readings
        tx = self.tx
        fresh &= self._sim_mask  # a real node sends its own frames
        if fresh & SENSOR_PRESSURE:
            v = tx["DEPTH"].values
            v[F.DEPTH.PRESSURE] = r.pressure_dbar
            v[F.DEPTH.STATUS] = 0.0
            tx["DEPTH"].emit()
        if fresh & SENSOR_AHRS:
            v = tx["AHRS_QUAT"].values
            # One sign convention on the wire (q0 >= 0): q and -q are the same attitude.
            s = -1.0 if r.q0 < 0.0 else 1.0
            v[F.AHRS_QUAT.Q0] = s * r.q0
            v[F.AHRS_QUAT.Q1] = s * r.q1
            v[F.AHRS_QUAT.Q2] = s * r.q2
            v[F.AHRS_QUAT.Q3] = s * r.q3
            tx["AHRS_QUAT"].emit()
            v = tx["AHRS_EULER"].values
            v[F.AHRS_EULER.ROLL] = r.roll_rad
            v[F.AHRS_EULER.PITCH] = r.pitch_rad
            v[F.AHRS_EULER.HEADING] = r.heading_rad % _TWO_PI
            v[F.AHRS_EULER.STATUS] = 0.0
            tx["AHRS_EULER"].emit()
            v = tx["AHRS_RATES"].values
            v[F.AHRS_RATES.P] = r.p_rps
            v[F.AHRS_RATES.Q] = r.q_rps
            v[F.AHRS_RATES.R] = r.r_rps
            tx["AHRS_RATES"].emit()
        if fresh & SENSOR_CTD:
            v = tx["CTD"].values
            v[F.CTD.CONDUCTIVITY] = r.ctd_conductivity_s_per_m
            v[F.CTD.TEMPERATURE] = r.ctd_temperature_c
            v[F.CTD.PRESSURE] = r.ctd_pressure_dbar
            tx["CTD"].emit()
        if fresh & SENSOR_GPS:
            v = tx["GPS_POS"].values
            v[F.GPS_POS.LAT] = r.gps_lat_deg
            v[F.GPS_POS.LON] = r.gps_lon_deg
            tx["GPS_POS"].emit()
            v = tx["GPS_STATUS"].values
            v[F.GPS_STATUS.FIX] = 2.0 if r.gps_fix else 0.0
            v[F.GPS_STATUS.SATS] = float(r.gps_sats)
            v[F.GPS_STATUS.HDOP] = 1.0
            tx["GPS_STATUS"].emit()
        if fresh & SENSOR_LEAK:
            v = tx["LEAK"].values
            v[F.LEAK.FLAGS] = 1.0 if r.leak else 0.0
            v[F.LEAK.HUMIDITY] = 90.0 if r.leak else 20.0
            tx["LEAK"].emit()
        if fresh & SENSOR_POWER:
            v = tx["POWER"].values
            v[F.POWER.VOLTAGE] = r.battery_voltage_v
            v[F.POWER.CURRENT] = r.battery_current_a
            v[F.POWER.ENERGY] = r.battery_energy_wh
            v[F.POWER.SOC] = 100.0 * self.plant.battery.state_of_charge
            tx["POWER"].emit()
        if fresh & SENSOR_ACTUATORS:
            p = self.plant
            if self._sim_buoyancy:
                v = tx["BUOYANCY_STATUS"].values
                v[F.BUOYANCY_STATUS.M_B] = r.fb_m_b_kg
                v[F.BUOYANCY_STATUS.OIL_VOLUME] = r.fb_oil_volume_m3 * 1000.0  # litres on the wire
                rate = p.buoyancy.rate_kg_per_s
                v[F.BUOYANCY_STATUS.PUMP_STATE] = 1.0 if rate < 0.0 else (2.0 if rate > 0.0 else 0.0)
                v[F.BUOYANCY_STATUS.FAULT_FLAGS] = 0.0
                tx["BUOYANCY_STATUS"].emit()
            if self._sim_mass:
                v = tx["MASS_STATUS"].values
                v[F.MASS_STATUS.R_MRX] = r.fb_r_mrx_m
                v[F.MASS_STATUS.GAMMA] = r.fb_gamma_rad % _TWO_PI
                moving = (1.0 if p.shifter.rate_mps != 0.0 else 0.0) + (
                    2.0 if p.rotator.rate_rps != 0.0 else 0.0
                )
                v[F.MASS_STATUS.MOVING] = moving
                v[F.MASS_STATUS.FAULT_FLAGS] = 0.0
                tx["MASS_STATUS"].emit()
            if self._sim_buoyancy:  # the release is hosted by the buoyancy-engine node
                v = tx["DROP_WEIGHT_STATUS"].values
                v[F.DROP_WEIGHT_STATUS.STATE] = 2.0 if r.fb_drop_weight_released else 0.0
                v[F.DROP_WEIGHT_STATUS.SOURCE] = float(self.drop_weight_source)
                tx["DROP_WEIGHT_STATUS"].emit()
        t_s = self.plant.t_s
        if t_s >= self._t_next_hb:
            self._t_next_hb += self.heartbeat_s
            uptime = float(int(t_s))
            for hb, node in zip(self._hb, self._hb_ids, strict=True):
                hb.values[0] = node
                hb.values[1] = 1.0
                hb.values[2] = uptime
                hb.emit()
        v = tx["SYNC"].values
        v[F.SYNC.STEP] = float(step % 65536)  # the low 16 bits on the wire; receivers unwrap
        v[F.SYNC.SIM_TIME] = t_s
        tx["SYNC"].emit()

    # ------------------------------------------------------------------ incoming
    def handle(self, frame_id: int, data: bytes | bytearray) -> None:
        """Apply one received frame (commands, releases, STEP_DONE); anything else is counted and ignored."""
        status = self.rx.feed(frame_id, data, self.plant.t_s)
        if not accepted(status):
            return
        if frame_id == self._id_fw_hb:
            self.fw_mode = int(self.rx.values["FW_HEARTBEAT"][F.FW_HEARTBEAT.MODE])
            return
        if frame_id == self._id_done:
            node = self._done[F.STEP_DONE.NODE]
            step = int(self._done[F.STEP_DONE.STEP])
            if node == float(NodeId.SAFETY):
                self.safety_done_step = step
            else:
                self.fw_done_step = step
            return
        p = self.plant
        if frame_id == self._id_st_mb:  # only subscribed with a real buoyancy engine
            p.buoyancy.follow(self.rx.values["BUOYANCY_STATUS"][F.BUOYANCY_STATUS.OIL_VOLUME] / 1000.0)
            self.feedback_applied += 1
            return
        if frame_id == self._id_st_mass:
            mv = self.rx.values["MASS_STATUS"]
            p.shifter.follow(mv[F.MASS_STATUS.R_MRX])
            p.rotator.follow(mv[F.MASS_STATUS.GAMMA])
            self.feedback_applied += 1
            return
        if frame_id == self._id_st_dw:
            dv = self.rx.values["DROP_WEIGHT_STATUS"]
            if dv[F.DROP_WEIGHT_STATUS.STATE] >= 2.0 and not p.truth.drop_weight_released:
                p.release_drop_weight()
                self.drop_weight_source = int(dv[F.DROP_WEIGHT_STATUS.SOURCE])
            self.feedback_applied += 1
            return
        if frame_id == self._id_cmd_mb:
            if self._cmd_mb[F.BUOYANCY_CMD.ENABLE] >= 0.5:
                self.target_m_b_kg = self._cmd_mb[F.BUOYANCY_CMD.TARGET_M_B]
        elif frame_id == self._id_cmd_sh:
            if self._cmd_sh[F.SHIFTER_CMD.ENABLE] >= 0.5:
                self.target_r_mrx_m = self._cmd_sh[F.SHIFTER_CMD.TARGET_R_MRX]
        elif frame_id == self._id_cmd_rot:
            if self._cmd_rot[F.ROTATOR_CMD.ENABLE] >= 0.5:
                self.target_gamma_rad = self._cmd_rot[F.ROTATOR_CMD.TARGET_GAMMA]
        else:  # a drop-weight command, from the firmware or the safety node
            if not self._sim_buoyancy:
                return  # the real buoyancy node hosts the release: its DROP_WEIGHT_STATUS tells the plant
            vals = self.rx.values["DROP_WEIGHT_CMD" if frame_id == self._id_dw else "SAFETY_DROP_WEIGHT_CMD"]
            if vals[0] >= 0.5 and int(vals[2]) == DROP_WEIGHT_ARM_KEY and not p.truth.drop_weight_released:
                p.release_drop_weight()
                self.drop_weight_source = int(vals[1])
            return
        self.commands_applied += 1
        p.set_targets(self.target_m_b_kg, self.target_r_mrx_m, self.target_gamma_rad)
