"""Any-angle refinement: the graph's cell path pulled taut and its vertices optimised in the continuous model
(plan/continuous.py), so that the route takes any heading the water allows, not only the move graph's.

Line of sight first (each vertex joined to the farthest later one whose straight segment is clear and no slower),
then coarse to fine: every vertex moved by a pattern search on the time of its two segments (roughly on the coarse
levels, to MIN_STEP on the finest), the segments quartered, again, down to two cells; last, vertices that a straight
segment replaces at no cost are dropped. The result is kept
only when it is faster than the graph's own route in the same model: never slower.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from numba import njit

from ..ahead_of_time import ahead_of_time
from ..ocean.gridmap import GridMap
from .cellpath import CellPath, any_heading_line
from .continuous import LINE, field_of, line_times, segment_time

SWEEPS = 400  # pattern-search sweeps per level, at most
MIN_STEP = 1e-2  # of a cell: a vertex is where it should be
COARSE = 0.02  # of a segment: where a vertex need be before the segments are halved (the next level moves it on)
SETTLED = 1e-5  # a sweep that gains less than this share of the time ends the level
MAX_SEGMENTS = 1024  # the finest level's segments, at most
DROP = 1e-7  # relative time a dropped vertex may cost
MARGIN = 0.45  # cells a new segment keeps off water that is not glidable, about as a cell centre does (the graph's own
# segments may pass nearer, past a corner)


@njit(cache=True)
def _pair(us, vs, times, depths, x0, y0, cell, scale, glidable, ax, ay, px, py, bx, by, t0, vg, margin):
    first = segment_time(us, vs, times, depths, x0, y0, cell, scale, glidable, ax, ay, px, py, t0, vg, margin)
    if not math.isfinite(first):
        return math.inf
    return first + segment_time(us, vs, times, depths, x0, y0, cell, scale, glidable, px, py, bx, by, t0 + first, vg,
                                margin)


@njit(cache=True)
def _shortcut(us, vs, times, depths, x0, y0, cell, scale, glidable, px, py, i, j, t, vg, along):
    direct = segment_time(us, vs, times, depths, x0, y0, cell, scale, glidable, px[i], py[i], px[j], py[j], t, vg,
                          MARGIN)
    return direct, direct <= along[j] - along[i]


@ahead_of_time(f"i8[::1]({LINE})")
@njit(cache=True)
def _taut(us, vs, times, depths, x0, y0, cell, scale, glidable, px, py, t0, vg):
    """Line of sight: the kept vertices, each joined to the farthest later one (found by doubling, then halving)
    whose segment is clear and no slower than the route between them."""
    seg = line_times(us, vs, times, depths, x0, y0, cell, scale, glidable, px, py, t0, vg)
    along = np.zeros(px.size)
    along[1:] = np.cumsum(seg)
    keep = [0]
    i, t = 0, t0
    n = px.size
    while i < n - 1:
        best, best_t, bad = i + 1, seg[i], -1
        span = 2
        while best < n - 1:
            j = min(i + span, n - 1)
            direct, ok = _shortcut(us, vs, times, depths, x0, y0, cell, scale, glidable, px, py, i, j, t, vg, along)
            if not ok:
                bad = j
                break
            best, best_t = j, direct
            span *= 2
        lo = best
        while bad > lo + 1:
            mid = (lo + bad) // 2
            direct, ok = _shortcut(us, vs, times, depths, x0, y0, cell, scale, glidable, px, py, i, mid, t, vg,
                                   along)
            if ok:
                lo, best, best_t = mid, mid, direct
            else:
                bad = mid
        keep.append(best)
        t += best_t
        i = best
    return np.array(keep)


@ahead_of_time(f"none({LINE}, f8, f8, f8)")
@njit(cache=True)
def _optimise(us, vs, times, depths, x0, y0, cell, scale, glidable, px, py, t0, vg, step0, least, total):
    """Move each inner vertex (in place) along and across its chord while the time of its two segments falls,
    until every step is below `least` or a sweep gains less than SETTLED of the `total` time."""
    n = px.size
    steps = np.full(n, step0)
    timed = times.size > 1  # currents that change in time: each vertex at the time the route reaches it
    for _ in range(SWEEPS):
        t = t0
        gained = 0.0
        for k in range(1, n - 1):
            cx, cy = px[k + 1] - px[k - 1], py[k + 1] - py[k - 1]
            chord = math.hypot(cx, cy)
            if steps[k] >= least and chord > 0.0:
                base = _pair(us, vs, times, depths, x0, y0, cell, scale, glidable, px[k - 1], py[k - 1], px[k],
                             py[k], px[k + 1], py[k + 1], t, vg, 0.0)  # as it is (a graph segment may be nearer)
                was = base
                ax, ay = cx / chord, cy / chord
                h = steps[k]
                moved = False
                for d in range(4):
                    dx = (-ay, ay, ax, -ax)[d] * h
                    dy = (ax, -ax, ay, -ay)[d] * h
                    trial = _pair(us, vs, times, depths, x0, y0, cell, scale, glidable, px[k - 1], py[k - 1],
                                  px[k] + dx, py[k] + dy, px[k + 1], py[k + 1], t, vg, MARGIN)
                    if trial < base:
                        base = trial
                        px[k] += dx
                        py[k] += dy
                        moved = True
                steps[k] = min(2.0 * h, step0) if moved else 0.5 * h
                if moved and math.isfinite(was):
                    gained += was - base
            if timed:
                t += segment_time(us, vs, times, depths, x0, y0, cell, scale, glidable, px[k - 1], py[k - 1], px[k],
                                  py[k], t, vg)
        if n <= 2 or steps[1:n - 1].max() < least or gained < SETTLED * total:
            break


@ahead_of_time("UniTuple(f8[::1], 2)(f8[::1], f8[::1], f8)")
@njit(cache=True)
def _halve(px, py, longest):
    """Every segment longer than `longest` split in two: the same line, with vertices free to move."""
    xs, ys = [px[0]], [py[0]]
    for k in range(px.size - 1):
        if math.hypot(px[k + 1] - px[k], py[k + 1] - py[k]) > longest:
            xs.append(0.5 * (px[k] + px[k + 1]))
            ys.append(0.5 * (py[k] + py[k + 1]))
        xs.append(px[k + 1])
        ys.append(py[k + 1])
    return np.array(xs), np.array(ys)


@ahead_of_time(f"b1[::1]({LINE})")
@njit(cache=True)
def _drop(us, vs, times, depths, x0, y0, cell, scale, glidable, px, py, t0, vg):
    """The vertices a straight segment replaces at no cost (within DROP of the time), as a keep mask."""
    keep = np.ones(px.size, dtype=np.bool_)
    last, t = 0, t0
    for k in range(1, px.size - 1):
        kept = _pair(us, vs, times, depths, x0, y0, cell, scale, glidable, px[last], py[last], px[k], py[k],
                     px[k + 1], py[k + 1], t, vg, 0.0)
        direct = segment_time(us, vs, times, depths, x0, y0, cell, scale, glidable, px[last], py[last], px[k + 1],
                              py[k + 1], t, vg, MARGIN)
        if math.isfinite(direct) and direct <= kept * (1.0 + DROP):
            keep[k] = False
        else:
            t += segment_time(us, vs, times, depths, x0, y0, cell, scale, glidable, px[last], py[last], px[k], py[k],
                              t, vg)
            last = k
    return keep


def refine_line(field: tuple, glidable: np.ndarray, px: np.ndarray, py: np.ndarray, t0: float, vg: float
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The refined vertices (x, y metres) and segment times of a clear polyline, or None when refining does not
    make it faster. `field` is (us[t, 1, y, x], vs, times, depths, x0, y0, cell, scale)."""
    args = (*field, glidable)
    cell = field[6]
    px, py = np.array(px, dtype=np.float64), np.array(py, dtype=np.float64)
    before = line_times(*args, px, py, t0, vg).sum()
    if not math.isfinite(before):
        return None
    kept = _taut(*args, px, py, t0, vg)
    px, py = px[kept], py[kept]
    length = float(np.hypot(np.diff(px), np.diff(py)).sum())
    finest = max(2.0 * cell, length / MAX_SEGMENTS)
    while True:
        seg_len = np.hypot(np.diff(px), np.diff(py))
        last = seg_len.max() <= 2.0 * finest
        typical = float(np.median(seg_len))
        _optimise(*args, px, py, t0, vg, 0.25 * typical, MIN_STEP * cell if last else COARSE * typical, before)
        if last:
            break
        px, py = _halve(*_halve(px, py, 2.0 * finest), 2.0 * finest)
    keep = _drop(*args, px, py, t0, vg)
    px, py = px[keep], py[keep]
    times = line_times(*args, px, py, t0, vg)
    if not times.sum() < before:
        return None
    return px, py, times


def refine(grid: GridMap, path: CellPath, speed: float) -> CellPath:
    """The path with its refined line (and the line's time as its travel time), or as it is when refining does not
    make it faster."""
    if not path.feasible or len(path.cells) < 2:
        return path
    if path.line is not None:
        px, py = path.line.x_m, path.line.y_m
    else:
        cells = np.asarray(path.cells)
        px, py = grid.x[cells[:, 0]], grid.y[cells[:, 1]]
    found = refine_line(field_of(grid), grid.glidable, px, py, path.depart_s, speed)
    if found is None:
        return path
    px, py, times = found
    line = any_heading_line(grid, px, py, times)
    return replace(path, line=line, travel_time_s=float(times.sum()),
                   distance_m=float(np.hypot(np.diff(px), np.diff(py)).sum()))
