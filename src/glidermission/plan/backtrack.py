"""The level-set planner's route: from the goal back down the gradient of the front's arrival times to the start,
the heading at each point the front's normal (compiled), then made a line the vehicle can fly."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..ocean.gridmap import GridMap
from ..ocean.sample import current_at
from .continuous import field_of, line_times

STALL = 16  # steps (a quarter cell each) without reaching earlier water: the gradient is no longer followed


@njit(cache=True)
def _bilinear(f, fx, fy):
    """f at fractional cell coordinates, non-finite corners left out (nan where none is finite)."""
    ny, nx = f.shape
    i = min(max(int(math.floor(fx)), 0), max(nx - 2, 0))
    j = min(max(int(math.floor(fy)), 0), max(ny - 2, 0))
    tx = min(max(fx - i, 0.0), 1.0)
    ty = min(max(fy - j, 0.0), 1.0)
    total = 0.0
    weight = 0.0
    for dj in range(2):
        for di in range(2):
            w = (tx if di else 1.0 - tx) * (ty if dj else 1.0 - ty)
            val = f[min(j + dj, ny - 1), min(i + di, nx - 1)]
            if w > 0.0 and math.isfinite(val):
                total += w * val
                weight += w
    return total / weight if weight > 0.0 else math.nan


@njit(cache=True)
def _backtrack(us, vs, times, depths, x0, y0, cell, scale, gx, gy, arrival, px, py, qx, qy, radius, exact, vg):
    """From the goal (qx, qy) back to within `radius` of the start (px, py), or into the water the front reached by
    `exact` (where the straight way from the start is the fastest): each step against the velocity of the heading
    down the arrival-time gradient; the points, goal first (an empty array: the gradient ran out)."""
    limit = 8 * (gx.shape[0] + gx.shape[1]) * 4
    xs = np.empty(limit)
    ys = np.empty(limit)
    n = 0
    x, y = qx, qy
    xmax, ymax = x0 + (arrival.shape[1] - 1) * cell, y0 + (arrival.shape[0] - 1) * cell
    earliest, at = math.inf, 0
    while n < limit:
        xs[n], ys[n] = x, y
        n += 1
        fx, fy = (x - x0) / cell, (y - y0) / cell
        t = _bilinear(arrival, fx, fy)
        if math.hypot(x - px, y - py) <= radius or t <= exact:
            return xs[:n], ys[:n]
        if t < earliest:
            earliest, at = t, n
        elif n - at > STALL:  # circling where the front near the start is too coarse to follow: joined from there
            return xs[:at], ys[:at]
        ax, ay = _bilinear(gx, fx, fy), _bilinear(gy, fx, fy)
        norm = math.hypot(ax, ay)
        if not (norm > 0.0 and math.isfinite(t)):
            break
        cu, cv = current_at(us, vs, times, depths, x0, y0, cell, x, y, 0.0, t, scale)
        vx, vy = vg * ax / norm + cu, vg * ay / norm + cv
        speed = math.hypot(vx, vy)
        if speed <= 0.0:
            break
        x = min(max(x - 0.25 * cell * vx / speed, x0), xmax)  # along the edge of the grid, where it is a wall
        y = min(max(y - 0.25 * cell * vy / speed, y0), ymax)
    return xs[:0], ys[:0]


def _gradient(arrival: np.ndarray, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """∂T/∂x, ∂T/∂y at cell centres: central where both neighbours are reached, one-sided where one is."""
    with np.errstate(invalid="ignore"):  # inf − inf where neither neighbour is reached: left out below
        gx, gy = (_derivative(arrival, cell, axis) for axis in (1, 0))
    return gx, gy


def _derivative(arrival: np.ndarray, cell: float, axis: int) -> np.ndarray:
    fwd = (np.roll(arrival, -1, axis) - arrival) / cell
    back = (arrival - np.roll(arrival, 1, axis)) / cell
    edge = [slice(None)] * 2
    edge[axis] = -1
    fwd[tuple(edge)] = np.inf
    edge[axis] = 0
    back[tuple(edge)] = np.inf
    f_ok, b_ok = np.isfinite(fwd), np.isfinite(back)
    g = np.where(f_ok & b_ok, 0.5 * (np.where(f_ok, fwd, 0) + np.where(b_ok, back, 0)),
                 np.where(f_ok, fwd, np.where(b_ok, back, np.nan)))
    return np.where(np.isfinite(arrival), g, np.nan)


def route(grid: GridMap, arrival: np.ndarray, exact: float, start: tuple[int, int], goal: tuple[int, int],
          speed: float, depart_s: float) -> tuple[np.ndarray, np.ndarray] | None:
    """The route (x, y metres) down the arrival times (absolute; exact until `exact`), clear of land and flyable;
    None where there is none."""
    field = field_of(grid)
    cell = grid.cell_size_m
    gx, gy = _gradient(arrival, cell)
    sx, sy = float(grid.x[start[0]]), float(grid.y[start[1]])
    xs, ys = _backtrack(*field[:-1], field[-1], gx, gy, arrival, sx, sy, float(grid.x[goal[0]]),
                        float(grid.y[goal[1]]), 1.5 * cell, exact, speed)
    qx, qy = float(grid.x[goal[0]]), float(grid.y[goal[1]])
    straight = (np.array([sx, qx]), np.array([sy, qy]))
    every = (np.concatenate([[sx], xs[::-1]]), np.concatenate([[sy], ys[::-1]])) if xs.size else straight
    keep = np.zeros(every[0].size, dtype=bool)
    keep[::4] = keep[-1] = True
    # a vertex a cell apart; all of them where that cuts a corner of land or leaves the cone of ground directions a
    # strong current allows; the straight way where the gradient runs out (the goal on the edge of that cone)
    for px, py in ((every[0][keep], every[1][keep]), every, straight):
        if np.isfinite(line_times(*field, grid.glidable, px, py, depart_s, speed)).all():
            break
    else:
        return None
    return px, py
