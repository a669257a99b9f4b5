"""Generated code (pymavlink mavgen output); do not edit, run ``duv mavlink regen``."""
