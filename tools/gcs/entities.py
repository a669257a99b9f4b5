"""Entity paths and the timeline of the ground station's recording (one place, so writer and readers agree).

Paths mirror the subsystems (Rerun's convention); the unit is in the name. The timeline ``sim_time`` is the
vehicle's ``time_boot_ms`` (simulated time in the lockstep harness).
"""

from __future__ import annotations

from typing import Final

TIMELINE: Final[str] = "sim_time"


class E:
    """Entity paths (class attributes, so a typo is an AttributeError, not a silent new entity)."""

    ROOT = "/duv"  # every path below starts with it (a fleet recording swaps it per vehicle)
    DEPTH = "/duv/nav/depth_m"
    SPEED = "/duv/nav/speed_mps"  # estimated horizontal speed
    VSPEED = "/duv/nav/vertical_speed_mps"  # + down
    CURRENT_N = "/duv/nav/current/north_mps"  # the vehicle's depth-averaged current estimate
    CURRENT_E = "/duv/nav/current/east_mps"
    PITCH = "/duv/attitude/pitch_deg"
    ROLL = "/duv/attitude/roll_deg"
    HEADING = "/duv/attitude/heading_deg"
    PITCH_SP = "/duv/setpoint/pitch_deg"
    HEADING_SP = "/duv/setpoint/heading_deg"
    SPEED_SP = "/duv/setpoint/speed_mps"
    M_B = "/duv/actuators/m_b_kg"
    M_B_TARGET = "/duv/actuators/target/m_b_kg"
    GAMMA = "/duv/actuators/gamma_deg"
    GAMMA_TARGET = "/duv/actuators/target/gamma_deg"
    R_MRX = "/duv/actuators/r_mrx_mm"
    R_MRX_TARGET = "/duv/actuators/target/r_mrx_mm"
    BATTERY_V = "/duv/power/battery_v"
    BATTERY_USED_WH = "/duv/power/consumed_wh"
    MODE = "/duv/mode"  # DuvMode number (HEARTBEAT custom_mode)
    ARMED = "/duv/armed"  # 1 armed, 0 disarmed (HEARTBEAT base_mode MAV_MODE_FLAG_SAFETY_ARMED)
    LEG = "/duv/mission/leg"
    CTD_TEMP = "/duv/ctd/temperature_c"
    CTD_COND = "/duv/ctd/conductivity_s_m"
    CTD_PRES = "/duv/ctd/pressure_dbar"
    LINK_QUALITY = "/duv/link/quality_pct"
    EVENTS = "/duv/events"  # STATUSTEXT and mode changes (TextLog)
    WORLD = "/duv/world"
    TRAJECTORY = "/duv/world/trajectory"  # Points3D, one per GLOBAL_POSITION_INT
    PATH = "/duv/world/path"  # LineStrips3D of the whole track (static, rewritten at each flush)
    HULL = "/duv/world/hull"  # Transform3D per ATTITUDE; the ellipsoid is static in its frame
    CTD_POINTS = "/duv/world/ctd"  # Points3D per CTD sample, coloured by temperature
    GEO = "/duv/geo"  # the map view's subtree (latitude / longitude, EPSG:4326 degrees)
    GEO_POSITION = "/duv/geo/position"  # GeoPoints, one per GLOBAL_POSITION_INT: the estimate at the cursor
    GEO_TRACK = "/duv/geo/track"  # GeoLineStrings of the whole track (static, rewritten at each flush)
    WAYPOINTS = "/duv/geo/waypoints"  # GeoPoints of the mission's waypoints, one row per mission received
    ROUTE = "/duv/geo/route"  # GeoLineStrings joining the waypoints in order (the planned route)
    MODES = "/duv/modes"  # the mode timeline: one SeriesPoints entity per mode name (MODES/<NAME>)
