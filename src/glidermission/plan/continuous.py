"""The continuous model a route is refined in: a straight segment of ground track, flown by a vehicle that holds
whatever heading keeps it on the segment, through the currents bilinear between cell centres (what the simulator
flies), those of the time it gets there; land and water too shallow to glide are walls (compiled).

A segment may only pass through glidable cells, and where it passes exactly through a cell corner the two other
cells there must be glidable too (the rule of the move graph, plan/moves.py, for segments of any direction).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..ahead_of_time import ahead_of_time
from ..ocean.gridmap import GridMap
from ..ocean.sample import current_at
from .cellpath import currents
from .velocity import ground_speed

SAMPLES_PER_CELL = 4  # midpoint samples of the current per cell length of segment
TIE = 1e-9  # of a cell: crossings this close are one corner


@njit(cache=True)
def _ok(glidable: np.ndarray, i: int, j: int) -> bool:
    ny, nx = glidable.shape
    return 0 <= i < nx and 0 <= j < ny and glidable[j, i]


@ahead_of_time("i8[:,::1](i8, i8, f8, f8, f8, f8)")
@njit(cache=True)
def segment_cells(ny: int, nx: int, ax: float, ay: float, bx: float, by: float) -> np.ndarray:
    """(n, 2) cells (x, y) a segment between fractional cell coordinates (cell centres at integers) passes through,
    and the two other cells at each cell corner it passes exactly through; cells off the grid are kept (a caller
    that needs them all on the grid checks)."""
    fx, fy = ax + 0.5, ay + 0.5
    gx, gy = bx + 0.5, by + 0.5
    i, j = int(math.floor(fx)), int(math.floor(fy))
    ti, tj = int(math.floor(gx)), int(math.floor(gy))
    dx, dy = gx - fx, gy - fy
    sx = 1 if dx > 0 else -1
    sy = 1 if dy > 0 else -1
    big = 1e30
    tdx = abs(1.0 / dx) if dx != 0 else big
    tdy = abs(1.0 / dy) if dy != 0 else big
    tx = ((i + 1 - fx) if dx > 0 else (fx - i)) * tdx if dx != 0 else big
    ty = ((j + 1 - fy) if dy > 0 else (fy - j)) * tdy if dy != 0 else big
    tie = TIE / max(abs(dx), abs(dy), 1e-300)
    out = np.empty((2 * (abs(ti - i) + abs(tj - j)) + 4, 2), dtype=np.int64)
    n = 0
    out[n, 0], out[n, 1] = i, j
    n += 1
    while (i != ti or j != tj) and n < out.shape[0] - 2:
        if abs(tx - ty) <= tie and tx < 1.0:  # exactly through a corner
            out[n, 0], out[n, 1] = i + sx, j
            out[n + 1, 0], out[n + 1, 1] = i, j + sy
            n += 2
            i += sx
            j += sy
            tx += tdx
            ty += tdy
        elif tx < ty:
            i += sx
            tx += tdx
        else:
            j += sy
            ty += tdy
        out[n, 0], out[n, 1] = i, j
        n += 1
    return out[:n]


@njit(cache=True)
def _clear(glidable: np.ndarray, ax: float, ay: float, bx: float, by: float) -> bool:
    cells = segment_cells(glidable.shape[0], glidable.shape[1], ax, ay, bx, by)
    k = 0
    while k < cells.shape[0] and _ok(glidable, cells[k, 0], cells[k, 1]):
        k += 1
    return k == cells.shape[0]


@njit(cache=True)
def segment_clear(glidable: np.ndarray, ax: float, ay: float, bx: float, by: float, margin: float = 0.0) -> bool:
    """Whether every cell the segment (fractional cell coordinates) needs is glidable, and with a margin (cells)
    those of the two segments beside it at that distance: a route kept off the edge of the glidable water, where
    a vehicle holding a heading between surfacings would clip it."""
    if not _clear(glidable, ax, ay, bx, by):
        return False
    length = math.hypot(bx - ax, by - ay)
    if margin <= 0.0 or length == 0.0:
        return True
    nx, ny = -(by - ay) / length * margin, (bx - ax) / length * margin
    return _clear(glidable, ax + nx, ay + ny, bx + nx, by + ny) and _clear(glidable, ax - nx, ay - ny, bx - nx,
                                                                          by - ny)


@njit(cache=True)
def segment_time(us: np.ndarray, vs: np.ndarray, times: np.ndarray, depths: np.ndarray, x0: float, y0: float,
                 cell: float, scale: float, glidable: np.ndarray, ax: float, ay: float, bx: float, by: float,
                 t0: float, vg: float, margin: float = 0.0) -> float:
    """Seconds to fly the segment from (ax, ay) to (bx, by) (metres) departing at t0; inf where it is not clear
    (by `margin` cells, segment_clear) or somewhere the current is too strong to hold the track."""
    fa, ga = (ax - x0) / cell, (ay - y0) / cell
    fb, gb = (bx - x0) / cell, (by - y0) / cell
    if not segment_clear(glidable, fa, ga, fb, gb, margin):
        return math.inf
    length = math.hypot(bx - ax, by - ay)
    if length == 0.0:
        return 0.0
    ex, ey = (bx - ax) / length, (by - ay) / length
    n = max(1, int(math.ceil(SAMPLES_PER_CELL * length / cell)))
    ds = length / n
    t = t0
    for k in range(n):
        s = (k + 0.5) * ds
        cu, cv = current_at(us, vs, times, depths, x0, y0, cell, ax + ex * s, ay + ey * s, 0.0, t, scale)
        speed = ground_speed(cu, cv, ex, ey, vg)
        if speed > 0.0 and times.size > 1:  # currents that change in time: those of the middle of the piece
            cu, cv = current_at(us, vs, times, depths, x0, y0, cell, ax + ex * s, ay + ey * s, 0.0,
                                t + 0.5 * ds / speed, scale)
            speed = ground_speed(cu, cv, ex, ey, vg)
        if speed <= 0.0:
            return math.inf
        t += ds / speed
    return t - t0


# The arguments of a line's flight: the field (field_of), the glidable cells, the line's points, departure and Vg.
LINE = "f4[:,:,:,::1], f4[:,:,:,::1], f8[::1], f8[::1], f8, f8, f8, f8, b1[:,::1], f8[::1], f8[::1], f8, f8"


@ahead_of_time(f"f8[::1]({LINE})")
@njit(cache=True)
def line_times(us: np.ndarray, vs: np.ndarray, times: np.ndarray, depths: np.ndarray, x0: float, y0: float,
               cell: float, scale: float, glidable: np.ndarray, px: np.ndarray, py: np.ndarray, t0: float,
               vg: float) -> np.ndarray:
    """Each segment's time of a polyline flown from its first vertex at t0 (inf from the first that cannot be)."""
    out = np.full(px.size - 1, math.inf)
    t = t0
    for k in range(px.size - 1):
        dt = segment_time(us, vs, times, depths, x0, y0, cell, scale, glidable, px[k], py[k], px[k + 1], py[k + 1],
                          t, vg)
        if not math.isfinite(dt):
            break
        out[k] = dt
        t += dt
    return out


def field_of(grid: GridMap) -> tuple:
    """The planners' currents as the continuous model reads them: (us[t, 1, y, x], vs, times, depths, x0, y0, cell,
    scale)."""
    us, vs, scale, times = currents(grid)
    return (us[:, None], vs[:, None], times, np.zeros(1), float(grid.x[0]), float(grid.y[0]),
            float(grid.cell_size_m), scale)
