"""The vehicle's MAVLink services, one module each (as PX4's ``src/modules/mavlink`` is split).

:class:`firmware_py.mavlink.endpoint.MavlinkEndpoint` assembles them; use that class, not these modules, from
outside the firmware. The services:

* :mod:`.receiver`: datagrams in, one at a time, within a per-call budget; frames classified and counted;
* :mod:`.commands`: every accepted COMMAND_LONG / COMMAND_INT declared as data, one validator in front;
* :mod:`.streams`: the periodic telemetry streams as one declared table with rate floors and ceilings;
* :mod:`.telemetry`: how each stream's message is filled from the flight software core;
* :mod:`.parameters`: the PARAM_* protocol over the parameter store;
* :mod:`.log_handler`: the LOG_* protocol serving the onboard science log;
* :mod:`.signing_storage`: signing timestamps persisted across restarts;
* :mod:`.counters`: what was received, rejected and sent.
"""
