"""Host tools: the ``duv`` command line, ground station, reports, field reconstruction, benchmarks."""
