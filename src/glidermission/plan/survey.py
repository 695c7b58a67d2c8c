"""A lawn-mower survey (`--transect A B --spacing KM --lines N`): N parallel lines, the first from A to B, each next
one `spacing` to the right of the one before (looking from A to B; a negative spacing lays them to the left), flown
back and forth; its line ends become the via points, in order."""

from __future__ import annotations

import math

import numpy as np

from ..errors import OptionError
from ..ocean.geo import Projection
from ..ocean.gridmap import GridMap

MAX_LINES = 200


def lawn_mower(grid: GridMap, a: tuple[float, float], b: tuple[float, float], spacing_km: float, lines: int
               ) -> list[tuple[float, float]]:
    """The line ends (lat, lon) in the order flown: A1 B1 B2 A2 A3 B3 …"""
    if grid.crs is None:
        raise OptionError("--transect needs a grid with a crs: its lines are laid out in kilometres on the map")
    if not (1 <= lines <= MAX_LINES):
        raise OptionError(f"--lines must be 1 to {MAX_LINES}; got {lines}")
    if not (math.isfinite(spacing_km) and spacing_km != 0.0):
        raise OptionError(f"--spacing must be a non-zero number of kilometres; got {spacing_km}")
    projection = Projection(grid.crs)
    (ax, bx), (ay, by) = projection.forward(np.array([a[1], b[1]]), np.array([a[0], b[0]]))
    length = math.hypot(bx - ax, by - ay)
    if length < grid.cell_size_m:
        raise OptionError(f"--transect: its two ends are {length:.0f} m apart, less than a cell "
                          f"({grid.cell_size_m:g} m); give a line at least a cell long")
    rx, ry = (by - ay) / length, -(bx - ax) / length  # to the right of A→B
    step = 1000.0 * spacing_km
    xs, ys = [], []
    for k in range(lines):
        ends = [(ax, ay), (bx, by)] if k % 2 == 0 else [(bx, by), (ax, ay)]
        for x, y in ends:
            xs.append(x + k * step * rx)
            ys.append(y + k * step * ry)
    lat, lon = projection.latlon(np.array(xs), np.array(ys))
    return [(float(p), float(q)) for p, q in zip(lat, lon)]
