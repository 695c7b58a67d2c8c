"""Coarse-to-fine for the largest grids: routes found on a grid FACTOR× coarser, then the search at full
resolution inside a corridor around them.

The coarse cells are blocks of FACTOR × FACTOR cells, joined by the plan's moves; a move out of a block takes
FACTOR times its length at the best ground speed along it of any of the block's cells: optimistic where a fast lane
is narrower than a block (a mean current per block would not do: a route along a jet's edge is lost in the jet's
mean), and one pass over the cells. The blocks of every coarse route within SLACK of the coarse optimum (arrival
from the start plus time on to the goal, two sweeps), widened by CORRIDOR blocks, make the corridor. The fine
search is the same planner on the full grid with every cell outside the corridor an obstacle, so the route keeps
every rule of the full grid (land, shallows, zones, moves); it is never faster than the full-resolution optimum
and, on the test maps, within 0.5 % of it (tests/test_coarse_to_fine.py). Where either stage finds no way, the
full grid is searched: the answer that there is no way is the full grid's to give.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np
from numba import njit

from ..ocean.gridmap import GridMap
from .cellpath import currents
from .move_bounds import block_speeds
from .moves import DX, DY, LENGTH, Moves, neighbourhood
from .neural import NeuralParams, neural_kernel
from .spec import PlannerSpec, Search

FACTOR = 4  # fine cells a side of a coarse cell
CORRIDOR = 2  # blocks added on every side of the near-optimal ones
SLACK = 0.01  # coarse routes this much slower than the coarse optimum are searched too
SNAPSHOTS = 12  # at most this many snapshots, evenly spread, for the coarse times of changing currents
MAX_SWEEPS = NeuralParams().max_sweeps
AUTO_CELLS = 4_000_000  # `auto`: coarse-to-fine on grids of more cells than this
COARSE_ALGORITHMS = ("astar", "neural")

Searcher = Callable[[GridMap, tuple[int, int], tuple[int, int], float, PlannerSpec, float], Search]


def wanted(grid: GridMap, spec: PlannerSpec) -> bool:
    """Whether this plan goes coarse to fine: `on`, or `auto` on a grid past AUTO_CELLS (small grids gain nothing)."""
    if spec.coarse_to_fine == "off" or spec.algorithm not in COARSE_ALGORITHMS:
        return False
    if spec.coarse_to_fine == "on":
        return min(grid.rows, grid.cols) >= 4 * FACTOR
    return grid.rows * grid.cols > AUTO_CELLS


@njit(cache=True)
def _block_times(best: np.ndarray, cell: float, factor: int, first: int) -> np.ndarray:
    """t[k, block]: each move out of a block at its fastest, `factor` times the move's length at the block's best
    ground speed along it (move_bounds.block_speeds; -1: no cell makes way along it, or the move leaves the grid)."""
    rows, cols, count = best.shape
    out = np.full((count, rows, cols), -1.0)
    for k in range(count):  # a move must land in a block of the grid
        for by in range(rows):
            for bx in range(cols):
                tx, ty = bx + DX[first + k], by + DY[first + k]
                if 0 <= tx < cols and 0 <= ty < rows and best[by, bx, k] > 0.0:
                    out[k, by, bx] = factor * LENGTH[first + k] * cell / best[by, bx, k]
    return out


def _reversed(t: np.ndarray, moves: Moves) -> np.ndarray:
    """The table of the moves turned round: entry k at a block is the time of the opposite move out of the block
    it comes from (so that the time-to-go sweep gives arrival times)."""
    back = np.full_like(t, -1.0)
    rows, cols = t.shape[1:]
    for k in range(moves.count):
        dx, dy = int(moves.dx[k]), int(moves.dy[k])
        opposite = moves.index(-dx, -dy)
        dst = back[opposite, max(0, dy):rows + min(0, dy), max(0, dx):cols + min(0, dx)]
        dst[...] = t[k, max(0, -dy):rows + min(0, -dy), max(0, -dx):cols + min(0, -dx)]
    return back


def near_optimal(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float,
                 neighbours: int) -> np.ndarray | None:
    """The blocks that some coarse route within SLACK of the coarse optimum passes, on the moves' fastest times
    (an optimistic coarse model: a fast lane narrower than a block still counts); None: no coarse way."""
    us, vs, scale, times = currents(grid)
    snapshots = np.unique(np.linspace(0, times.size - 1, min(times.size, SNAPSHOTS)).round().astype(np.int64))
    m = neighbourhood(neighbours)
    best = block_speeds(us, vs, scale, snapshots, grid.glidable, speed, FACTOR, m.first, m.count)
    t = _block_times(best, grid.cell_size_m, FACTOR, m.first)
    del best  # as large as the times (400 MB at 25 M cells, 32 moves): not held through the sweeps
    if grid.series is not None:
        grid.series.release()
    (sx, sy), (gx, gy) = ((c[0] // FACTOR, c[1] // FACTOR) for c in (start, goal))
    to_go = neural_kernel(t, gx, gy, 0.0, MAX_SWEEPS, m.dx, m.dy)[0]
    since = neural_kernel(_reversed(t, m), sx, sy, 0.0, MAX_SWEEPS, m.dx, m.dy)[0]
    best = to_go[sy, sx]
    return None if not np.isfinite(best) else to_go + since <= (1.0 + SLACK) * best


def corridor(shape: tuple[int, int], band: np.ndarray) -> np.ndarray:
    """The fine cells within CORRIDOR blocks of the band's."""
    from scipy.ndimage import maximum_filter

    near = maximum_filter(band.astype(np.uint8), size=2 * CORRIDOR + 1, mode="constant").astype(bool)
    return np.repeat(np.repeat(near, FACTOR, axis=0), FACTOR, axis=1)[:shape[0], :shape[1]]


def coarse_to_fine(search: Searcher, grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float,
                   spec: PlannerSpec, depart_s: float) -> Search:
    """The planner's search inside the corridor of the coarse routes; the full grid's where either finds no way."""
    below = replace(spec, coarse_to_fine="off")
    band = near_optimal(grid, start, goal, speed, spec.neighbours)
    if band is not None:
        inside = corridor(grid.shape, band)
        fine = search(grid.keeping_out(~inside), start, goal, speed, below, depart_s)
        if fine.cells is not None:
            return replace(fine, corridor=int((inside & grid.glidable).sum()))
    return search(grid, start, goal, speed, below, depart_s)
