"""Wire contracts of the DUV: the CAN database and its fast codecs, the MAVLink dialect, shared enums.

This package imports nothing else of ours (an import-linter contract holds it to that).
"""
