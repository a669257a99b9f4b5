"""A run's time series, recorded by the harness at a fixed decimation for checks, reports and summaries.

Columns are named; storage is one preallocated float64 array grown by doubling (the harness is not flight
software, but a mission of hours still should not append to Python lists per step).
"""

from __future__ import annotations

import numpy as np

#: Columns every run records (SI units, angles in radians, depth positive down).
COLUMNS: tuple[str, ...] = (
    "t_s",
    "x_m",
    "y_m",
    "depth_m",
    "roll_rad",
    "pitch_rad",
    "heading_rad",
    "u_mps",
    "speed_mps",
    "vz_mps",
    "m_b_kg",
    "gamma_rad",
    "r_mrx_m",
    "m_b_target_kg",
    "gamma_target_rad",
    "r_mrx_target_m",
    "mode",
    "theta_d_rad",
    "psi_d_rad",
    "u_d_mps",
    "battery_wh",
    "drop_weight_released",
    "leg",  # the firmware's mission leg (0-based, as leg[i] in the mission file); NaN when not known here
    # cumulative plant steps each actuator spent at its rate limit (checks take the share over a window)
    "r_mrx_sat_steps",
    "gamma_sat_steps",
    "m_b_sat_steps",
)
INDEX: dict[str, int] = {name: i for i, name in enumerate(COLUMNS)}


class Trace:
    """Rows of :data:`COLUMNS`, appended in time order."""

    def __init__(self, capacity: int = 4096) -> None:
        self._data = np.zeros((max(capacity, 16), len(COLUMNS)))
        self.n = 0

    def append(self, row: np.ndarray) -> None:
        """Append one row (a float array of len(COLUMNS))."""
        if self.n == self._data.shape[0]:
            grown = np.zeros((2 * self._data.shape[0], len(COLUMNS)))
            grown[: self.n] = self._data
            self._data = grown
        self._data[self.n] = row
        self.n += 1

    def col(self, name: str) -> np.ndarray:
        """A view of one column over the recorded rows."""
        return self._data[: self.n, INDEX[name]]

    @classmethod
    def from_columns(cls, columns: dict[str, np.ndarray]) -> Trace:
        """A trace holding ``columns`` (e.g. a run's ``trace.npz``); columns it lacks read as NaN."""
        n = len(columns["t_s"])
        tr = cls(capacity=n)
        tr._data[:n] = np.nan
        for name, values in columns.items():
            if name in INDEX:
                tr._data[:n, INDEX[name]] = values
        tr.n = n
        return tr

    def as_dict(self) -> dict[str, np.ndarray]:
        """Copies of every column (for saving)."""
        return {name: self._data[: self.n, i].copy() for i, name in enumerate(COLUMNS)}
