"""Campaigns: many ``duv run`` cases (seeds x plant x ocean x faults x controllers) on one Dask engine."""
