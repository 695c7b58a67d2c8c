"""Is the time-dependent A* exact here? It is when a later departure never arrives earlier (FIFO).

Checked on the field as the mission meets it: for every move out of every cell of the path and for a
sample of moves elsewhere, at every snapshot time and half-way between (from the departure to the
arrival), a later departure must not arrive earlier, and a move that cannot be made must not become
possible by waiting. Where it fails, waiting somewhere could beat the plan, which the planner does not do.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..ocean.gridmap import GridMap
from .cellpath import currents
from .moves import neighbourhood
from .spec import FifoCheck
from .velocity import bracket, move_allowed, move_time_at

SAMPLE = 20_000  # moves checked away from the path
CHUNK = 16  # sample times per call


@njit(cache=True)
def _check(us, vs, scale, times, water, xs, ys, rows, samples, first, last, before, failed, worst, vg, cell):
    """Samples first .. last − 1 of every move; `before` carries each move's last time, `failed` whether any of its
    times failed (a move is counted once), worst[0] the most a later departure gained."""
    for p in range(xs.size):
        x, y, row = xs[p], ys[p], rows[p]
        if not move_allowed(water, x, y, row):
            continue
        for s in range(first, last):
            i, j, w = bracket(times, samples[s])
            tau = move_time_at(us, vs, scale, i, j, w, x, y, row, vg, cell)
            if s > 0 and tau >= 0.0:
                if before[p] < 0.0:
                    failed[p] = True
                    worst[0] = np.inf
                elif samples[s] + tau < samples[s - 1] + before[p] - 1e-6:
                    failed[p] = True
                    worst[0] = max(worst[0], samples[s - 1] + before[p] - samples[s] - tau)
            before[p] = tau


def check_fifo(grid: GridMap, cells: np.ndarray, speed: float, neighbours: int, depart_s: float,
               arrive_s: float, seed: int = 0) -> FifoCheck:
    """Whether a later departure ever arrives sooner on the moves that matter: the time-dependent A* is exact
    only where none does."""
    us, vs, scale, times = currents(grid)
    inside = times[(times > depart_s) & (times < arrive_s)]
    marks = np.unique(np.concatenate([[depart_s], inside, [min(arrive_s, times[-1])]]))
    samples = np.unique(np.concatenate([marks, (marks[:-1] + marks[1:]) / 2.0]))
    moves = neighbourhood(neighbours)
    rng = np.random.default_rng(seed)
    wy, wx = np.nonzero(grid.glidable)
    pick = rng.choice(wx.size, size=min(SAMPLE // moves.count + 1, wx.size), replace=False)
    px = np.concatenate([cells[:, 0], wx[pick]]).astype(np.int64)
    py = np.concatenate([cells[:, 1], wy[pick]]).astype(np.int64)
    xs = np.repeat(px, moves.count)
    ys = np.repeat(py, moves.count)
    rows = np.tile(np.arange(moves.first, moves.first + moves.count, dtype=np.int64), px.size)
    before, failed, worst = np.full(xs.size, -2.0), np.zeros(xs.size, dtype=np.bool_), np.zeros(1)
    for first in range(0, samples.size, CHUNK):  # a series in a scratch file gives back the snapshots passed
        last = min(first + CHUNK, samples.size)
        _check(us, vs, scale, times, grid.glidable, xs, ys, rows, samples, first, last, before, failed, worst, speed,
               grid.cell_size_m)
        if grid.series is not None:
            grid.series.release(grid.series.bracket(samples[last])[0] if last < samples.size else None)
    return FifoCheck(moves_checked=int(xs.size), times_checked=int(samples.size), violations=int(failed.sum()),
                     worst_gain_s=float(worst[0]))
