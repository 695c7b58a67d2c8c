"""A* heuristic: the least time any combination of moves could take to make good the displacement to the goal.

Each move k cannot be flown faster than the best ground speed along its direction anywhere on the map, so it
costs at least c_k = ΔL·|d_k| / v_k. Every path to the goal is a sum of moves whose vectors add up to the
displacement D, so its time is at least the linear programme min Σ n_k c_k subject to Σ n_k d_k = D, n ≥ 0.
By duality that is max λ·D over the polygon {λ : λ·d_k ≤ c_k for all k}, attained at one of its vertices; so
h(D) = max over the (at most K) vertices of λ·D: admissible, consistent, and much tighter than the isotropic
ΔL·|D| / max(|Vc| + Vg) where the currents favour some directions (a jet) over others.
"""

from __future__ import annotations

import numpy as np

from ..ocean.gridmap import GridMap
from .moves import Moves

SAFETY = 1.0 - 1e-9  # rounding in the vertices must never make h exceed the true cost


def best_speeds(grid: GridMap, moves: Moves, speed: float) -> np.ndarray:
    """The largest ground speed along each move's direction over all water cells and every snapshot (≤ 0: never
    possible)."""
    water = grid.glidable
    series = grid.series
    snapshots = (series.snapshot(i) for i in range(len(series))) if series is not None else [(grid.u, grid.v)]
    out = np.zeros(moves.count)
    for su, sv in snapshots:
        u, v = su[water].astype(np.float64), sv[water].astype(np.float64)
        for k in range(moves.count):
            along = u * moves.ex[k] + v * moves.ey[k]
            disc = along * along - (u * u + v * v) + speed * speed
            ok = disc >= 0.0
            if ok.any():
                out[k] = max(out[k], float((along[ok] + np.sqrt(disc[ok])).max()))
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
    found = []
    for i in range(moves.count):
        for j in range(i + 1, moves.count):
            a = np.array([d[i], d[j]])
            if abs(np.linalg.det(a)) < 1e-12:
                continue
            lam = np.linalg.solve(a, [costs[i], costs[j]])
            if np.all(d @ lam <= costs * (1.0 + 1e-12) + 1e-12):
                found.append(lam)
    points = np.unique(np.round(np.array(found), 12), axis=0) * SAFETY
    return np.ascontiguousarray(points[:, 0]), np.ascontiguousarray(points[:, 1])
