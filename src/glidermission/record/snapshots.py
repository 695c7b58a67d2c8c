"""The currents a recording shows: every snapshot the mission meets, or the one field when it is static."""

from __future__ import annotations

import numpy as np

from ..ocean.gridmap import GridMap
from ..plan.cellpath import CellPath

MAX_FRAMES = 48  # at most this many snapshots per recording, evenly spread over the mission


def mission_snapshots(grid: GridMap, path: CellPath) -> list[tuple[float, int | None]]:
    """(seconds after the departure, snapshot index; None: the static field) of each snapshot from the one in force
    at the departure to the last before the arrival, read one at a time with `currents_of`."""
    series = grid.series
    if series is None:
        return [(0.0, None)]
    depart = path.depart_s
    arrive = depart + (path.travel_time_s or 0.0)
    times = series.times_s
    first = max(int(np.searchsorted(times, depart, side="right")) - 1, 0)
    last = max(int(np.searchsorted(times, arrive, side="left")), first)
    chosen = np.arange(first, min(last, len(times) - 1) + 1)
    if chosen.size > MAX_FRAMES:
        chosen = chosen[np.unique(np.linspace(0, chosen.size - 1, MAX_FRAMES).round().astype(int))]
    return [(max(float(times[i]) - depart, 0.0), int(i)) for i in chosen]


def currents_of(grid: GridMap, snapshot: int | None) -> tuple[np.ndarray, np.ndarray]:
    """u, v in m/s of one snapshot of `mission_snapshots` (NaN: no current): a month of snapshots is never decoded
    at once, and a series in a scratch file gives the snapshot's pages back."""
    if snapshot is None or grid.series is None:
        return grid.u, grid.v
    u, v = grid.series.snapshot(snapshot)
    grid.series.release(snapshot + 1)
    return u, v
