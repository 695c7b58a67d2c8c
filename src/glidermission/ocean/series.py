"""Currents that change in time: snapshots of a forecast on the grid's cells.

The current at time t is linear in time between the bracketing snapshots and held at the first before it
begins and at the last after it ends. Snapshots are kept as float32 (about 0.03 mm/s at 1 m/s, far below
any product's precision), so a 10-day hourly window of a 1000 × 1000 grid fits in 2 GB.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CurrentSeries:
    """u, v[time, y, x] (m/s along the grid axes) at `times_s` seconds after `t0` (UTC ISO 8601), ascending."""

    t0: str
    times_s: np.ndarray
    u: np.ndarray
    v: np.ndarray

    def __len__(self) -> int:
        return len(self.times_s)

    @property
    def end_s(self) -> float:
        return float(self.times_s[-1])

    def bracket(self, t: float) -> tuple[int, float]:
        """(i, w): the current at t is (1 − w)·snapshot i + w·snapshot i + 1 (w = 0 when held)."""
        times = self.times_s
        if len(times) == 1 or t <= times[0]:
            return 0, 0.0
        if t >= times[-1]:
            return len(times) - 1, 0.0
        i = int(np.searchsorted(times, t, side="right")) - 1
        return i, float((t - times[i]) / (times[i + 1] - times[i]))

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The whole field at time t, float64."""
        i, w = self.bracket(t)
        if w == 0.0:
            return self.u[i].astype(np.float64), self.v[i].astype(np.float64)
        return ((1.0 - w) * self.u[i] + w * self.u[i + 1]).astype(np.float64), \
            ((1.0 - w) * self.v[i] + w * self.v[i + 1]).astype(np.float64)

    def value(self, x: int, y: int, t: float) -> tuple[float, float]:
        """The current of one cell at time t."""
        i, w = self.bracket(t)
        j = min(i + 1, len(self) - 1)
        return (float((1.0 - w) * self.u[i, y, x] + w * self.u[j, y, x]),
                float((1.0 - w) * self.v[i, y, x] + w * self.v[j, y, x]))

    def scaled(self, k: float) -> CurrentSeries:
        return CurrentSeries(self.t0, self.times_s, (self.u * k).astype(np.float32), (self.v * k).astype(np.float32))
