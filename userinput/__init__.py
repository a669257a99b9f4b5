"""Bad user input and the files it comes in: the one error type and the one TOML reader.

The bottom layer: every package (the flight software, the plant, the wire contracts, the harness and the
host tools) may import it, and it imports nothing of ours. ``errors.ConfigError`` is what every loader and
option parser raises for input a user can fix; ``toml_file.read_toml`` is how every file is read.
"""

import duv_native  # noqa: F401  (first: it decides whether the native build of the hot modules loads)
