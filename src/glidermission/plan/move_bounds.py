"""The least a move can cost near each cell: what lets A* pass over a move before working out its cost.

A move that could not better its neighbour's label even at its least cost cannot better it at all. The least cost
anywhere on the map (heuristic.move_costs) is set by the strongest current along the move, which in a jet is
a fraction of what the move costs away from it; the least cost near the cell, over the blocks of BLOCK × BLOCK
cells around it (every cell a move out of the block touches lies within them), passes over twice as many moves
on a strong jet (half the moves' costs worked out, a third of the search at 32 moves). A field that changes in
time keeps the bound of the whole map: a block's would have to hold over every snapshot and blend.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..ocean.gridmap import GridMap
from .heuristic import SAFETY
from .moves import Moves

BLOCK = 32  # cells a side; moves reach 3 cells, so a move out of a block touches only it and its neighbours


@njit(cache=True)
def _block_speeds(u: np.ndarray, v: np.ndarray, water: np.ndarray, ex: np.ndarray, ey: np.ndarray, vg: float,
                  block: int, out: np.ndarray) -> None:
    """out[by, bx, k]: the greatest ground speed along (ex[k], ey[k]) over the water cells of each block (0 where
    none is possible). A cell's current along e plus Vg bounds its speed, so once a block's best is up only the
    cells that could beat it take the root."""
    ny, nx = water.shape
    for by in range(out.shape[0]):
        for bx in range(out.shape[1]):
            best = out[by, bx]
            for y in range(by * block, min((by + 1) * block, ny)):
                for x in range(bx * block, min((bx + 1) * block, nx)):
                    if not water[y, x]:
                        continue
                    cu, cv = u[y, x], v[y, x]
                    for k in range(ex.size):
                        along = cu * ex[k] + cv * ey[k]
                        if along + vg > best[k]:
                            across = cv * ex[k] - cu * ey[k]
                            if abs(across) <= vg:
                                best[k] = max(best[k], along + math.sqrt(vg * vg - across * across))


def near_move_costs(grid: GridMap, moves: Moves, speed: float, costs: np.ndarray, by_time: bool
                    ) -> tuple[np.ndarray, int]:
    """(lower[by, bx, k], block): a lower bound of move k's cost from any cell (x, y) of block (y // block,
    x // block), never below `costs` (the bound anywhere); the whole map is one block where the currents change in
    time or the cost is distance."""
    if not by_time or grid.series is not None:
        return (costs * SAFETY)[None, None, :], max(grid.rows, grid.cols)
    blocks = (-(-grid.rows // BLOCK), -(-grid.cols // BLOCK))
    best = np.zeros((*blocks, moves.count))
    _block_speeds(grid.u, grid.v, grid.glidable, np.ascontiguousarray(moves.ex), np.ascontiguousarray(moves.ey),
                  speed, BLOCK, best)
    padded = np.pad(best, ((1, 1), (1, 1), (0, 0)))
    around = np.max([padded[1 + a:1 + a + blocks[0], 1 + b:1 + b + blocks[1]] for a in (-1, 0, 1)
                     for b in (-1, 0, 1)], axis=0)
    near = grid.cell_size_m * moves.length / np.maximum(around, 1e-3 * speed)
    return np.ascontiguousarray(np.maximum(near, costs) * SAFETY), BLOCK


def warm_up() -> None:
    """Load the compiled kernel once, so that planner timings exclude loading it."""
    _block_speeds(np.zeros((1, 1)), np.zeros((1, 1)), np.ones((1, 1), dtype=np.bool_), np.ones(1), np.zeros(1), 1.0,
                  BLOCK, np.zeros((1, 1, 1)))
