"""Host tools: the ``duv`` command line, ground station, reports, field reconstruction, benchmarks."""

import duv_native  # noqa: F401  (first: it decides whether the native build of the hot modules loads)
