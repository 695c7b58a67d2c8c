"""The currents a recording shows: every snapshot the mission meets, or the one field when it is static."""

from __future__ import annotations

import numpy as np

from ..ocean.gridmap import GridMap
from ..plan.cellpath import CellPath

MAX_FRAMES = 48  # at most this many snapshots per recording, evenly spread over the mission


def mission_snapshots(grid: GridMap, path: CellPath) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """(seconds after the departure, u, v) of each snapshot from the one in force at the departure to the last
    before the arrival."""
    series = grid.series
    if series is None:
        return [(0.0, grid.u, grid.v)]
    depart = path.depart_s
    arrive = depart + (path.travel_time_s or 0.0)
    times = series.times_s
    first = max(int(np.searchsorted(times, depart, side="right")) - 1, 0)
    last = max(int(np.searchsorted(times, arrive, side="left")), first)
    chosen = np.arange(first, min(last, len(times) - 1) + 1)
    if chosen.size > MAX_FRAMES:
        chosen = chosen[np.unique(np.linspace(0, chosen.size - 1, MAX_FRAMES).round().astype(int))]
    return [(max(float(times[i]) - depart, 0.0), *series.snapshot(int(i))) for i in chosen]
