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

SAFETY = 1.0 - 1e-9  # rounding must never make a bound (h, a move's least cost) exceed the true cost
CHUNK = 8  # snapshot pairs a call bounds, after which a series in a scratch file gives them back
BANDS = 1024  # bands of v in the table of currents that cannot raise a best
ROWS = 256  # rows after which that table is made again from the bests as they stand
MARGIN = 1e-9  # m/s: the table errs inside, far beyond any rounding of the speeds it stands for


@njit(cache=True)
def _inside(best: np.ndarray, ex: np.ndarray, ey: np.ndarray, vg: float, lo: np.ndarray, hi: np.ndarray
            ) -> tuple[float, float]:
    """The currents that cannot raise any direction's best, P = {c : c·e_k + Vg ≤ best_k − MARGIN for all k}, as a
    table: for each of `lo.size` bands of v (m/s) over [−R, R], R = max best − Vg (P lies within it: the moves hold
    north and south), the u interval [lo, hi] inside P over the whole band. P is convex, so a band's interval is
    the overlap of those at its two edges. Returns (v at the first band, bands per m/s)."""
    r = best.max() - vg
    if r <= 0.0:  # nothing is known yet: no table (0 bands per m/s)
        return 0.0, 0.0
    width = 2.0 * r / lo.size
    previous_lo, previous_hi = np.inf, -np.inf
    for edge in range(lo.size + 1):
        v = -r + edge * width
        a, b = -np.inf, np.inf
        for k in range(best.size):
            rhs = best[k] - vg - MARGIN - v * ey[k]
            if ex[k] > 1e-12:
                b = min(b, rhs / ex[k])
            elif ex[k] < -1e-12:
                a = max(a, rhs / ex[k])
            elif rhs < 0.0:
                a, b = np.inf, -np.inf
        if edge > 0:
            lo[edge - 1], hi[edge - 1] = max(a, previous_lo), min(b, previous_hi)
        previous_lo, previous_hi = a, b
    return -r, 1.0 / width


@njit(cache=True)
def _best_speeds(us: np.ndarray, vs: np.ndarray, scale: float, water: np.ndarray, ex: np.ndarray, ey: np.ndarray,
                 vg: float, out: np.ndarray, first: int, last: int) -> None:
    """An upper bound of the ground speed along each direction (ex, ey) over the water cells and every current
    the search can meet: each snapshot, and between two snapshots every blend of them (the planners blend in time).

    A blend c = (1 − w)·a + w·b makes good c·e + √(Vg² − (c·e⊥)²) along e, at most max(a·e, b·e) + √(Vg² − p²)
    with p the least |c·e⊥| on the blend (0 where its sign changes); with one snapshot the bound is the speed
    itself. The bests only rise, so most cells cannot raise any: those whose currents lie in P (_inside, made
    again every ROWS rows from the bests as they stand) are passed over after two lookups (1.9x quicker over a
    forecast series at 32 moves). Of the rest, a cell looks only at the directions whose best is below its reach
    (|Vc| + Vg), from the weakest up, and passes over a direction whose best its current along it plus Vg cannot
    beat. Each cell passed over could raise nothing, so the bound is the greatest over every cell, as a full pass
    finds it. Raises `out` over the pairs first .. last − 1.
    """
    ny, nx = water.shape
    lo, hi = np.empty(BANDS), np.empty(BANDS)
    base, per = 0.0, 0.0
    for t in range(first, last):
        after = min(t + 1, us.shape[0] - 1)
        for y in range(ny):
            if y % ROWS == 0:
                base, per = _inside(out, ex, ey, vg, lo, hi)
            order = np.argsort(out)  # directions from the weakest best up, as they stand at this row's start
            start = out[order]  # bests only rise: a direction after one at least a cell's reach is out of it too
            best, sx, sy = start.copy(), ex[order], ey[order]
            for x in range(nx):
                if not water[y, x]:
                    continue
                au, av = us[t, y, x] * scale, vs[t, y, x] * scale
                bu, bv = us[after, y, x] * scale, vs[after, y, x] * scale
                qa, qb = (av - base) * per, (bv - base) * per  # both currents' bands in the table, if any
                if per > 0.0 and 0.0 <= qa < BANDS and 0.0 <= qb < BANDS:
                    ja, jb = int(qa), int(qb)
                    if lo[ja] <= au <= hi[ja] and lo[jb] <= bu <= hi[jb]:  # both in P: no blend raises a best
                        continue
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
