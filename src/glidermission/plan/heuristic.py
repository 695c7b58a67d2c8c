"""A* heuristic: the least time any combination of moves could take to make good the displacement to the goal.

Each move k cannot be flown faster than the best ground speed along its direction anywhere on the map, at any
time (between snapshots too: best_speeds), so it costs at least c_k = ΔL·|d_k| / v_k. Every path to the goal is a
sum of moves whose vectors add up to the displacement D, so its time is at least the linear programme
min Σ n_k c_k subject to Σ n_k d_k = D, n ≥ 0.
By duality that is max λ·D over the polygon {λ : λ·d_k ≤ c_k for all k}, attained at one of its vertices; so
h(D) = max over the (at most K) vertices of λ·D: admissible, consistent, and much tighter than the isotropic
ΔL·|D| / max(|Vc| + Vg) where the currents favour some directions (a jet) over others.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..ocean.gridmap import GridMap
from .cellpath import currents
from .moves import Moves

SAFETY = 1.0 - 1e-9  # rounding in the vertices must never make h exceed the true cost
CHUNK = 8  # snapshot pairs a call bounds, after which a series in a scratch file gives them back


@njit(cache=True)
def _best_speeds(us: np.ndarray, vs: np.ndarray, scale: float, water: np.ndarray, ex: np.ndarray, ey: np.ndarray,
                 vg: float, out: np.ndarray, first: int, last: int) -> None:
    """An upper bound of the ground speed along each direction (ex, ey) over the water cells and every current
    the search can meet: each snapshot, and between two snapshots every blend of them (the planners blend in time).

    A blend c = (1 − w)·a + w·b makes good c·e + √(Vg² − (c·e⊥)²) along e, at most max(a·e, b·e) + √(Vg² − p²)
    with p the least |c·e⊥| on the blend (0 where its sign changes); with one snapshot the bound is the speed
    itself. Any direction gains at most |Vc| + Vg (the cell's reach), so a cell looks only at the directions whose
    best so far is below its reach, from the weakest up (most of the ocean is far weaker than its strongest
    current), and passes over a direction whose best its current along it plus Vg cannot beat. Raises `out` over
    the pairs first .. last − 1.
    """
    ny, nx = water.shape
    for t in range(first, last):
        after = min(t + 1, us.shape[0] - 1)
        for y in range(ny):
            order = np.argsort(out)  # directions from the weakest best up, as they stand at this row's start
            start = out[order]  # bests only rise: a direction after one at least a cell's reach is out of it too
            best, sx, sy = start.copy(), ex[order], ey[order]
            for x in range(nx):
                if not water[y, x]:
                    continue
                au, av = us[t, y, x] * scale, vs[t, y, x] * scale
                bu, bv = us[after, y, x] * scale, vs[after, y, x] * scale
                reach = math.sqrt(max(au * au + av * av, bu * bu + bv * bv)) + vg
                for k in range(sx.size):
                    if start[k] >= reach:
                        break
                    along = max(au * sx[k] + av * sy[k], bu * sx[k] + bv * sy[k])
                    if along + vg > best[k]:  # else this cell cannot raise direction k's best
                        pa = au * -sy[k] + av * sx[k]
                        pb = bu * -sy[k] + bv * sx[k]
                        p = 0.0 if pa * pb <= 0.0 else min(abs(pa), abs(pb))
                        if p <= vg:
                            best[k] = max(best[k], along + math.sqrt(vg * vg - p * p))
            out[order] = best


def best_speeds(grid: GridMap, moves: Moves, speed: float) -> np.ndarray:
    """An upper bound of the ground speed along each move's direction anywhere, at any time (≤ 0: never possible)."""
    us, vs, scale, _ = currents(grid)
    out = np.zeros(moves.count)
    ex, ey = np.ascontiguousarray(moves.ex), np.ascontiguousarray(moves.ey)
    pairs = max(us.shape[0] - 1, 1)
    for first in range(0, pairs, CHUNK):  # a series in a scratch file gives back the snapshots it has passed
        last = min(first + CHUNK, pairs)
        _best_speeds(us, vs, scale, grid.glidable, ex, ey, speed, out, first, last)
        if grid.series is not None:
            grid.series.release(last)
    return out


def move_costs(grid: GridMap, moves: Moves, speed: float, by_time: bool) -> np.ndarray:
    """c_k: a lower bound of the cost of move k anywhere (time, or distance for the traditional A*)."""
    if not by_time:
        return grid.cell_size_m * moves.length
    # a direction no cell can make good is never used by a path: any finite cost is still a lower bound
    fastest = np.maximum(best_speeds(grid, moves, speed), 1e-3 * speed)
    return grid.cell_size_m * moves.length / fastest


def vertices(moves: Moves, costs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The vertices of {λ : λ·d_k ≤ c_k} (seconds per cell east and north)."""
    d = np.stack([moves.dx, moves.dy], axis=1).astype(float)
    i, j = np.triu_indices(moves.count, 1)  # every pair of constraints met with equality, solved at once (Cramer)
    det = d[i, 0] * d[j, 1] - d[i, 1] * d[j, 0]
    i, j, det = i[np.abs(det) >= 1e-12], j[np.abs(det) >= 1e-12], det[np.abs(det) >= 1e-12]
    lam = np.stack([(costs[i] * d[j, 1] - costs[j] * d[i, 1]) / det,
                    (d[i, 0] * costs[j] - d[j, 0] * costs[i]) / det], axis=1)
    inside = np.all(lam @ d.T <= costs * (1.0 + 1e-12) + 1e-12, axis=1)
    points = np.unique(np.round(lam[inside], 12), axis=0) * SAFETY
    return np.ascontiguousarray(points[:, 0]), np.ascontiguousarray(points[:, 1])
