<?xml version="1.0"?>
<!--
  DUV dialect: the dual-modal (Argo float / underwater glider) vehicle's own MAVLink messages.

  Everything a common.xml message already carries goes in that message (see docs/protocol_mavlink.md);
  this file holds only what none fits. Regenerate the Python module with `duv mavlink regen`.

  Message id range: 58000 - 58099 (58000 - 58005 and 58010 used). Why it is safe:
    - no dialect bundled with pymavlink 2.4.50 uses an id in 53000 - 59999 (a test scans them all);
      42000 - 42999 (the range examples often suggest) is taken by icarous.xml, which ardupilotmega.xml
      and all.xml include, so a ground station built from all.xml would mis-decode it;
    - upstream all.xml allocates new ranges upwards from 52100 ("52100 - ? < 60000"), and 60000+ is
      storm32/AVSSUAS: 58000 is the far end of the free band, the last to be handed out.
  Commands: none of our own; the vehicle accepts standard MAV_CMDs only (docs/protocol_mavlink.md). Mission
  items: MAV_CMD_DUV_* in the user range 31100 - 31199 (mission items only, never COMMAND_LONG).
  Enum values are protocol/enums.py's (DuvMode, Fault, Actuator); tests hold them in step. Never renumber.
-->
<mavlink>
  <!-- development.xml includes common.xml and adds the standard-modes microservice (AVAILABLE_MODES,
       CURRENT_MODE, AVAILABLE_MODES_MONITOR, MAV_MODE_PROPERTY) that ground stations read our mode names from -->
  <include>development.xml</include>
  <enums>
    <enum name="DUV_MODE">
      <description>Top-level vehicle mode (= protocol.enums.DuvMode). Also HEARTBEAT.custom_mode.</description>
      <entry value="0" name="DUV_MODE_BOOT">
        <description>Start-up: self tests, waiting for sensors.</description>
      </entry>
      <entry value="1" name="DUV_MODE_SURFACE">
        <description>At the surface, vertical, antenna up: GPS fix, ground link.</description>
      </entry>
      <entry value="2" name="DUV_MODE_ARGO_DESCENT">
        <description>Argo mode: sinking vertically to the park depth.</description>
      </entry>
      <entry value="3" name="DUV_MODE_ARGO_PARK">
        <description>Argo mode: neutrally buoyant at the park depth.</description>
      </entry>
      <entry value="4" name="DUV_MODE_ARGO_ASCENT">
        <description>Argo mode: rising vertically.</description>
      </entry>
      <entry value="5" name="DUV_MODE_TO_GLIDE">
        <description>Transition vertical to glide (rotate the eccentric mass under, shift the mass).</description>
      </entry>
      <entry value="6" name="DUV_MODE_GLIDE_DOWN">
        <description>Glider mode: gliding down.</description>
      </entry>
      <entry value="7" name="DUV_MODE_GLIDE_UP">
        <description>Glider mode: gliding up.</description>
      </entry>
      <entry value="8" name="DUV_MODE_TO_ARGO">
        <description>Transition glide to vertical.</description>
      </entry>
      <entry value="9" name="DUV_MODE_ABORT">
        <description>Abort: drop weight released, full buoyancy, vertical.</description>
      </entry>
      <entry value="10" name="DUV_MODE_SAFE">
        <description>At the surface after an abort or the mission end: hold buoyancy, wait for the ground.</description>
      </entry>
    </enum>
    <enum name="DUV_FAULT" bitmask="true">
      <description>Fault bits (= protocol.enums.Fault).</description>
      <entry value="0" name="DUV_FAULT_NONE">
        <description>No fault.</description>
      </entry>
      <entry value="1" name="DUV_FAULT_LEAK">
        <description>Water inside the hull.</description>
      </entry>
      <entry value="2" name="DUV_FAULT_DEPTH_LIMIT">
        <description>Deeper than the mission's depth limit.</description>
      </entry>
      <entry value="4" name="DUV_FAULT_PRESSURE_TIMEOUT">
        <description>No pressure (depth) sample within its timeout.</description>
      </entry>
      <entry value="8" name="DUV_FAULT_AHRS_TIMEOUT">
        <description>No attitude sample within its timeout.</description>
      </entry>
      <entry value="16" name="DUV_FAULT_CTD_TIMEOUT">
        <description>No CTD sample within its timeout.</description>
      </entry>
      <entry value="32" name="DUV_FAULT_ACTUATOR_BUOYANCY">
        <description>Buoyancy engine not following its command.</description>
      </entry>
      <entry value="64" name="DUV_FAULT_ACTUATOR_SHIFTER">
        <description>Mass shifter not following its command.</description>
      </entry>
      <entry value="128" name="DUV_FAULT_ACTUATOR_ROTATOR">
        <description>Eccentric-mass rotator not following its command.</description>
      </entry>
      <entry value="256" name="DUV_FAULT_BATTERY_LOW">
        <description>Battery below its reserve.</description>
      </entry>
      <entry value="512" name="DUV_FAULT_MISSION_TIMEOUT">
        <description>Mission (or one leg of it) took longer than allowed.</description>
      </entry>
      <entry value="1024" name="DUV_FAULT_ATTITUDE_EXCURSION">
        <description>Pitch or roll outside the safe envelope.</description>
      </entry>
      <entry value="2048" name="DUV_FAULT_CAN_SILENCE">
        <description>A CAN node stopped sending its heartbeat.</description>
      </entry>
      <entry value="4096" name="DUV_FAULT_GROUND_LINK_LOST">
        <description>No ground-station HEARTBEAT within its timeout (at the surface).</description>
      </entry>
      <entry value="8192" name="DUV_FAULT_GPS_TIMEOUT">
        <description>No GPS fix at the surface within its timeout.</description>
      </entry>
    </enum>
    <enum name="DUV_ACTUATOR">
      <description>Actuator identifiers (= protocol.enums.Actuator); bit (1 &lt;&lt; value) in DUV_ACTUATOR_STATE.limit_flags.</description>
      <entry value="0" name="DUV_ACTUATOR_BUOYANCY">
        <description>Buoyancy engine (oil bladder): variable ballast m_b.</description>
      </entry>
      <entry value="1" name="DUV_ACTUATOR_SHIFTER">
        <description>Moving-mass shifter: axial position r_mrx.</description>
      </entry>
      <entry value="2" name="DUV_ACTUATOR_ROTATOR">
        <description>Eccentric-mass rotator: angle gamma.</description>
      </entry>
      <entry value="3" name="DUV_ACTUATOR_DROP_WEIGHT">
        <description>Emergency drop weight (released once, never re-armed in flight).</description>
      </entry>
    </enum>
    <enum name="MAV_CMD">
      <description>DUV mission items (the user range, 31100 - 31199; firmware_py/mission.py maps them to legs). Each leg is one leg item followed by its optional modifier items (DUV_LEG_OPTIONS, DUV_HEADING, NAV_WAYPOINT); item 0 is DUV_MISSION_LIMITS.</description>
      <entry value="31100" name="MAV_CMD_DUV_MISSION_LIMITS" hasLocation="false" isDestination="false">
        <description>Mission header (item 0): the mission-wide limits and choices.</description>
        <param index="1" label="Max depth" units="m" minValue="1">Depth limit (the failsafes enforce it).</param>
        <param index="2" label="Max duration" units="s" minValue="1">Mission duration limit.</param>
        <param index="3" label="Controller" minValue="0" maxValue="2" increment="1">Glide controller: 0 backstepping, 1 mimo, 2 pid.</param>
        <param index="4" label="Arm at start" minValue="0" maxValue="2" increment="1">0 the caller's default, 1 auto, 2 operator.</param>
        <param index="5" reserved="true" default="0"/>
        <param index="6" reserved="true" default="0"/>
        <param index="7" reserved="true" default="0"/>
      </entry>
      <entry value="31101" name="MAV_CMD_DUV_ARGO_PROFILE" hasLocation="false" isDestination="false">
        <description>An Argo leg: a vertical profile on the buoyancy engine (descend, park, ascend).</description>
        <param index="1" label="Target depth" units="m" minValue="0">Profile depth.</param>
        <param index="2" label="Park depth" units="m" minValue="0">Park depth (= target depth: no park).</param>
        <param index="3" label="Park time" units="s" minValue="0">Time at the park depth.</param>
        <param index="4" label="Descent speed" units="m/s">Descent speed.</param>
        <param index="5" label="Flags" minValue="0" maxValue="3" increment="1">Bit 0: start with the ascent; bit 1: end at the target depth (no ascent).</param>
        <param index="6" reserved="true" default="0"/>
        <param index="7" label="Ascent speed" units="m/s">Ascent speed.</param>
      </entry>
      <entry value="31102" name="MAV_CMD_DUV_GLIDE_LEG" hasLocation="false" isDestination="false">
        <description>A glide leg: a sawtooth between two depths (the heading or waypoint follows in DUV_HEADING or NAV_WAYPOINT).</description>
        <param index="1" label="Top" units="m" minValue="0">Top of the depth band.</param>
        <param index="2" label="Bottom" units="m" minValue="0">Bottom of the depth band.</param>
        <param index="3" label="Pitch down" units="deg">Pitch of the down glide (negative).</param>
        <param index="4" label="Pitch up" units="deg">Pitch of the up glide (positive).</param>
        <param index="5" label="Yo count" minValue="0" increment="1">Down-and-up cycles (0: until the leg's time).</param>
        <param index="6" label="Flags" minValue="0" maxValue="11" increment="1">Bit 0: start up; bit 1: course over ground; bits 2-3: on_unreachable (0 continue, 1 hold, 2 surface).</param>
        <param index="7" label="Speed" units="m/s">Surge speed setpoint.</param>
      </entry>
      <entry value="31103" name="MAV_CMD_DUV_SURFACE_INTERVAL" hasLocation="false" isDestination="false">
        <description>A surface leg: stay at the surface (GPS fix, ground link) for the interval.</description>
        <param index="1" label="Interval" units="s" minValue="0">Time at the surface.</param>
        <param index="2" reserved="true" default="0"/>
        <param index="3" reserved="true" default="0"/>
        <param index="4" reserved="true" default="0"/>
        <param index="5" reserved="true" default="0"/>
        <param index="6" reserved="true" default="0"/>
        <param index="7" reserved="true" default="0"/>
      </entry>
      <entry value="31104" name="MAV_CMD_DUV_LEG_OPTIONS" hasLocation="false" isDestination="false">
        <description>Options of the leg item before it; NaN: absent (the leg's default).</description>
        <param index="1" label="Until" units="s">End the leg at this mission time.</param>
        <param index="2" label="Speed up" units="m/s">Glide: the up glide's speed.</param>
        <param index="3" label="Pitch min" units="deg">Glide waypoint leg: the smallest pitch magnitude the navigator may choose.</param>
        <param index="4" label="Max speed" units="m/s">Glide waypoint leg: the largest speed the navigator may choose.</param>
        <param index="5" reserved="true" default="0"/>
        <param index="6" reserved="true" default="0"/>
        <param index="7" reserved="true" default="0"/>
      </entry>
      <entry value="31105" name="MAV_CMD_DUV_HEADING" hasLocation="false" isDestination="false">
        <description>Heading of the leg item before it: hold, or ramp from a start heading at a rate to it.</description>
        <param index="1" label="Heading" units="deg">Heading to hold, clockwise from north.</param>
        <param index="2" label="Ramp rate" units="deg/s">0: no ramp.</param>
        <param index="3" label="Ramp start" units="deg">Heading the ramp starts from.</param>
        <param index="4" reserved="true" default="0"/>
        <param index="5" reserved="true" default="0"/>
        <param index="6" reserved="true" default="0"/>
        <param index="7" reserved="true" default="0"/>
      </entry>
    </enum>
  </enums>
  <messages>
    <message id="58000" name="DUV_CTD_SAMPLE">
      <description>One CTD (conductivity, temperature, depth) science sample, 0.5 Hz by default, with where and when it was taken. Position is the GPS fix at the surface and the dead-reckoned estimate underwater (see position_estimated).</description>
      <field type="uint32_t" name="time_boot_ms" units="ms">Time since boot (simulated time in the simulator) when the sample was taken.</field>
      <field type="uint32_t" name="sample_seq">Sample sequence number since boot (gaps show lost samples).</field>
      <field type="float" name="conductivity" units="S/m">Electrical conductivity of sea water.</field>
      <field type="float" name="temperature" units="degC">In-situ temperature (ITS-90).</field>
      <field type="float" name="pressure" units="dbar">Sea pressure (absolute minus 10.1325 dbar).</field>
      <field type="float" name="depth" units="m">Depth, positive down.</field>
      <field type="int32_t" name="lat" units="degE7">Latitude (WGS84).</field>
      <field type="int32_t" name="lon" units="degE7">Longitude (WGS84).</field>
      <field type="uint8_t" name="position_estimated">0: lat/lon from a GPS fix; 1: dead-reckoned estimate.</field>
    </message>
    <message id="58001" name="DUV_ACTUATOR_STATE">
      <description>Internal actuators: measured positions, targets and the commanded rates (u_c), 1 Hz by default.</description>
      <field type="uint32_t" name="time_boot_ms" units="ms">Time since boot (simulated time in the simulator).</field>
      <field type="float" name="m_b" units="kg">Variable ballast mass, positive heavier (feedback).</field>
      <field type="float" name="m_b_target" units="kg">Variable ballast mass the mode machine asks for.</field>
      <field type="float" name="m_b_rate_cmd" units="kg/s">Commanded ballast rate (saturated).</field>
      <field type="float" name="oil_volume" units="m^3">Oil volume in the external bladder (feedback).</field>
      <field type="float" name="r_mrx" units="m">Moving-mass axial position (feedback).</field>
      <field type="float" name="r_mrx_target" units="m">Moving-mass axial position the mode machine asks for.</field>
      <field type="float" name="r_mrx_rate_cmd" units="m/s">Commanded moving-mass rate (saturated).</field>
      <field type="float" name="gamma" units="rad">Eccentric-mass rotation angle (feedback).</field>
      <field type="float" name="gamma_target" units="rad">Eccentric-mass rotation angle the mode machine asks for.</field>
      <field type="float" name="gamma_rate_cmd" units="rad/s">Commanded rotation rate (saturated).</field>
      <field type="uint8_t" name="limit_flags" display="bitmask">Bit (1 &lt;&lt; DUV_ACTUATOR) set while that actuator sits at a range or rate limit.</field>
      <field type="uint8_t" name="drop_weight_released">1 once the drop weight has been released, else 0.</field>
    </message>
    <message id="58002" name="DUV_MODE_DETAIL">
      <description>Mode machine detail that HEARTBEAT.custom_mode cannot carry, 1 Hz and on every mode change.</description>
      <field type="uint32_t" name="time_boot_ms" units="ms">Time since boot (simulated time in the simulator).</field>
      <field type="uint8_t" name="mode" enum="DUV_MODE">Current mode.</field>
      <field type="uint16_t" name="leg_index">Index of the mission leg being flown (0-based).</field>
      <field type="uint16_t" name="yo_count">Glide yos (down-and-up cycles) completed in this leg.</field>
      <field type="float" name="theta_d" units="rad">Pitch setpoint, positive nose up.</field>
      <field type="float" name="psi_d" units="rad">Heading setpoint, clockwise from north.</field>
      <field type="float" name="u_d" units="m/s">Surge speed setpoint.</field>
      <field type="float" name="depth_target" units="m">Depth the current mode is heading for (park or inflection depth); NaN if none.</field>
      <field type="uint32_t" name="faults" enum="DUV_FAULT" display="bitmask">Active fault bits.</field>
      <field type="float" name="time_in_mode" units="s">Time since the current mode was entered.</field>
      <extensions/>
      <field type="float" name="eta" units="s">Waypoint leg: estimated time of arrival from now at the best glide's progress (0 once within the arrival radius); NaN without a waypoint or when no glide makes progress.</field>
      <field type="float" name="progress" units="m/s">Waypoint leg: best speed made good toward the waypoint through the estimated current (negative: losing ground); NaN without a waypoint.</field>
    </message>
    <message id="58003" name="DUV_SCHED_STATS">
      <description>Flight-software scheduler health, 0.2 Hz by default (counters since boot, maxima since the last report).</description>
      <field type="uint32_t" name="time_boot_ms" units="ms">Time since boot (simulated time in the simulator).</field>
      <field type="uint32_t" name="tick_count">Control ticks run since boot.</field>
      <field type="uint32_t" name="overrun_count">Ticks that did not finish within their period, since boot.</field>
      <field type="uint32_t" name="max_jitter_us" units="us">Largest tick start lateness since the last report.</field>
      <field type="uint32_t" name="max_exec_us" units="us">Longest tick execution time since the last report.</field>
      <field type="uint32_t" name="tick_period_us" units="us">Nominal tick period.</field>
      <field type="uint32_t" name="bad_frame_count">Wire frames (CAN or MAVLink) dropped as malformed, since boot.</field>
    </message>
    <message id="58004" name="DUV_LOG_SUMMARY">
      <description>End-to-end check for a science log downloaded with the common LOG_* protocol (LOG_REQUEST_LIST / LOG_ENTRY / LOG_REQUEST_DATA / LOG_DATA). Sent after each LOG_ENTRY, so the ground can verify the reassembled file, not just each chunk.</description>
      <field type="uint16_t" name="id">Log id, as in LOG_ENTRY.id.</field>
      <field type="uint32_t" name="size" units="bytes">Log size, as in LOG_ENTRY.size.</field>
      <field type="uint32_t" name="crc32">CRC-32 (IEEE 802.3, zlib.crc32) of the whole log.</field>
      <field type="uint32_t" name="sample_count">CTD samples in the log.</field>
      <field type="uint32_t" name="first_sample_seq">DUV_CTD_SAMPLE.sample_seq of the first sample in the log.</field>
      <field type="uint32_t" name="last_sample_seq">DUV_CTD_SAMPLE.sample_seq of the last sample in the log.</field>
    </message>
    <message id="58005" name="DUV_CURRENT_ESTIMATE">
      <description>The depth-averaged water current the vehicle has estimated (the GPS fix at surfacing against the dead-reckoned position, over the time submerged); dead reckoning adds it underwater and waypoint legs crab into it. 0.2 Hz by default.</description>
      <field type="uint32_t" name="time_boot_ms" units="ms">Time since boot (simulated time in the simulator).</field>
      <field type="float" name="current_n" units="m/s">North component of the current (the direction it flows toward), positive north.</field>
      <field type="float" name="current_e" units="m/s">East component of the current, positive east.</field>
      <field type="uint16_t" name="update_count">Estimates made since boot (0: none yet; the components are then 0).</field>
    </message>
    <message id="58010" name="DUV_MISSION_STATE">
      <description>Which mission version flies and which is staged (MISSION_CURRENT in this pymavlink's common.xml has no mission_id), 0.2 Hz, on a change and after each MISSION_ACK.</description>
      <field type="uint32_t" name="time_boot_ms" units="ms">Time since boot (simulated time in the simulator).</field>
      <field type="uint32_t" name="running_id">Opaque id of the mission flying (0: none); changes with every accepted upload once swapped in.</field>
      <field type="uint32_t" name="staged_id">Opaque id of an accepted mission waiting for the next surfacing (0: none).</field>
      <field type="uint32_t" name="fence_id">Opaque id of the stored geofence (0: none).</field>
      <field type="uint16_t" name="running_count">Items of the running mission.</field>
      <field type="uint16_t" name="staged_count">Items of the staged mission (0: none).</field>
      <field type="uint8_t" name="last_result" enum="MAV_MISSION_RESULT">Result of the last upload.</field>
      <extensions/>
      <field type="uint16_t" name="leg_index">Index of the leg of the running mission being flown (0-based; as DUV_MODE_DETAIL.leg_index, wrapping mod 65,536). MISSION_CURRENT.seq is its leg item's seq, not this index. An extension field: readers built from the older XML ignore it.</field>
    </message>
  </messages>
</mavlink>
