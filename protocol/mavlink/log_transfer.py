"""The science-log download's wire constants (MAVLink LOG_REQUEST_LIST / LOG_REQUEST_DATA / LOG_DATA).

Shared by the vehicle's log service (firmware_py/mavlink/log_handler.py) and the ground station's
downloader (tools/gcs/logdl.py), so neither end imports the other's code. docs/protocol_mavlink.md.
"""

from __future__ import annotations

from typing import Final

#: LOG_DATA payload size [bytes] (MAVLink common.xml: ``uint8_t data[90]``; tests/test_layering.py holds it
#: to pymavlink's dialect).
LOG_CHUNK_BYTES: Final[int] = 90
#: The one log the vehicle offers: the whole onboard log (append-only, so a later snapshot extends it).
SCIENCE_LOG_ID: Final[int] = 1
