"""What A* knows of a move's cost before working it out: the least it can cost anywhere (the heuristic's c_k) and
the least it can cost near its cell, which lets A* pass over a move that could not better its neighbour's label.

The least cost anywhere is set by the strongest current along the move, which in a jet is a fraction of what the
move costs away from it; the least cost near the cell, over the blocks of BLOCK × BLOCK cells around it (every cell
a move out of the block touches lies within them), passes over twice as many moves on a strong jet (half the moves'
costs worked out, a third of the search at 32 moves). One pass over the cells gives both. A field that changes in
time keeps the bound anywhere (heuristic.move_costs) for both: a block's would have to hold over every snapshot
and blend.

The same best speeds over blocks of 4 × 4 cells (at a series' spread snapshots) are coarse-to-fine's coarse moves."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..ahead_of_time import ahead_of_time
from ..ocean.gridmap import GridMap
from .cellpath import currents
from .heuristic import SAFETY, move_costs
from .moves import EX, EY, Moves
from .velocity import ground_speed

BLOCK = 32  # cells a side; moves reach 3 cells, so a move out of a block touches only it and its neighbours


@ahead_of_time("f8[:,:,::1](f4[:,:,::1], f4[:,:,::1], f8, i8[::1], b1[:,::1], f8, i8, i8, i8)")
@njit(cache=True)
def block_speeds(us: np.ndarray, vs: np.ndarray, scale: float, snapshots: np.ndarray, water: np.ndarray, vg: float,
                 block: int, first: int, count: int) -> np.ndarray:
    """best[by, bx, k]: the greatest ground speed along each move (table rows first .. first + count) over the water
    cells of each block of block × block cells, at any of `snapshots` of us, vs[time, y, x] (m/s = value × scale;
    0 where no cell makes way along it). A cell's current along the move plus Vg bounds its speed (the margin
    covers the root's rounding), so once a block's best is up only the cells that could beat it take the root."""
    ny, nx = water.shape
    best = np.zeros((-(-ny // block), -(-nx // block), count))
    ex, ey = EX[first:first + count].copy(), EY[first:first + count].copy()
    reach = vg * (1.0 + 1e-9)
    for s in snapshots:
        for by in range(best.shape[0]):
            for bx in range(best.shape[1]):
                here = best[by, bx]
                for y in range(by * block, min((by + 1) * block, ny)):
                    for x in range(bx * block, min((bx + 1) * block, nx)):
                        if not water[y, x]:
                            continue
                        u, v = us[s, y, x] * scale, vs[s, y, x] * scale
                        for k in range(count):
                            if u * ex[k] + v * ey[k] + reach > here[k]:
                                here[k] = max(here[k], ground_speed(u, v, ex[k], ey[k], vg))
    return best


@dataclass(frozen=True)
class MoveBounds:
    """What A* knows of the moves' costs before working one out."""

    anywhere: np.ndarray  # c_k: the least cost of move k anywhere, at any time (the heuristic's)
    near: np.ndarray  # [by, bx, k]: the least from a cell of block (y // block, x // block), lowered by SAFETY
    block: int


def move_bounds(grid: GridMap, moves: Moves, speed: float, by_time: bool) -> MoveBounds:
    """The bounds of a search; on a static field by time, the bound anywhere is the blocks' greatest (one pass over
    the cells for both), else heuristic.move_costs and the whole map one block."""
    if not by_time or grid.series is not None:
        anywhere = move_costs(grid, moves, speed, by_time)
        return MoveBounds(anywhere, (anywhere * SAFETY)[None, None, :], max(grid.rows, grid.cols))
    us, vs, scale, _ = currents(grid)
    best = block_speeds(us, vs, scale, np.zeros(1, dtype=np.int64), grid.glidable, speed, BLOCK, moves.first,
                        moves.count)
    rows, cols = best.shape[:2]
    padded = np.pad(best, ((1, 1), (1, 1), (0, 0)))
    around = np.max([padded[1 + a:1 + a + rows, 1 + b:1 + b + cols] for a in (-1, 0, 1) for b in (-1, 0, 1)], axis=0)
    length = grid.cell_size_m * moves.length
    floor = 1e-3 * speed  # a direction no cell makes way along is never used: any finite cost still bounds it
    anywhere = length / np.maximum(best.max(axis=(0, 1)), floor)
    return MoveBounds(anywhere, np.ascontiguousarray(length / np.maximum(around, floor) * SAFETY), BLOCK)


def warm_up() -> None:
    """Load the compiled kernel once, so that planner timings exclude loading it."""
    z = np.zeros((1, 1, 1), dtype=np.float32)
    block_speeds(z, z, 1.0, np.zeros(1, dtype=np.int64), np.ones((1, 1), dtype=np.bool_), 1.0, BLOCK, 0, 8)
