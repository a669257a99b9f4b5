"""Wire contracts of the DUV: the CAN database and its fast codecs, the MAVLink dialect, shared enums.

This package imports nothing else of ours (an import-linter contract holds it to that).
"""

import duv_native  # noqa: F401  (first: it decides whether the native build of the hot modules loads)
