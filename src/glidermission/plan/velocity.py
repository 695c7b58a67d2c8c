"""The paper's velocity model (eqs. 5-12): ground speed along a move through a current.

The vehicle holds a through-water velocity of magnitude Vg; the current Vc adds to it. To make good
the direction e, the ground speed V solves V² − 2(Vc·e)V + |Vc|² − Vg² = 0; the larger positive
root is taken and no positive real root means the move cannot be made.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..ahead_of_time import ahead_of_time
from .moves import DX, DY, EX, EY, PIECE_LEN, PIECE_OX, PIECE_OY, PIECES, WATER_OX, WATER_OY, WATERS

MIN_SPEED = 1e-9  # m/s; a "root" below this is rounding of a zero root, not a way to travel


@njit(cache=True)
def ground_speed(u: float, v: float, ex: float, ey: float, vg: float) -> float:
    """Ground speed along unit vector (ex, ey); -1.0 when the move is infeasible."""
    along = u * ex + v * ey
    disc = along * along - (u * u + v * v) + vg * vg
    if disc < 0.0:
        return -1.0
    speed = along + math.sqrt(disc)
    return speed if speed > MIN_SPEED else -1.0


@njit(cache=True)
def move_allowed(water: np.ndarray, x: int, y: int, row: int) -> bool:
    """The move of table row `row` (plan/moves.py) from (x, y) stays on the grid and every cell it needs is water."""
    ny, nx = water.shape
    for i in range(WATERS[row]):
        cx = x + WATER_OX[row, i]
        cy = y + WATER_OY[row, i]
        if cx < 0 or cy < 0 or cx >= nx or cy >= ny or not water[cy, cx]:
            return False
    return True


@njit(cache=True)
def move_time(u: np.ndarray, v: np.ndarray, x: int, y: int, row: int, vg: float, cell: float) -> float:
    """Travel time of the move of table row `row` from (x, y), which move_allowed has let through: Σ piece length /
    piece ground speed; -1.0 if a piece cannot be flown.

    Kept apart from move_allowed: one compiled call doing both runs several times slower in the search loops.
    """
    ex = EX[row]
    ey = EY[row]
    total = 0.0
    for i in range(PIECES[row]):
        cx = x + PIECE_OX[row, i]
        cy = y + PIECE_OY[row, i]
        speed = ground_speed(np.float64(u[cy, cx]), np.float64(v[cy, cx]), ex, ey, vg)  # float32 kept, float64 used
        if speed <= 0.0:
            return -1.0
        total += PIECE_LEN[row, i] * cell / speed
    return total


@njit(cache=True)
def bracket(times: np.ndarray, t: float) -> tuple[int, int, float]:
    """(i, j, w): the current at time t is (1 − w)·snapshot i + w·snapshot j; held at the ends."""
    n = times.size
    if n == 1 or t <= times[0]:
        return 0, 0, 0.0
    if t >= times[n - 1]:
        return n - 1, n - 1, 0.0
    i = np.searchsorted(times, t, side="right") - 1
    return i, i + 1, (t - times[i]) / (times[i + 1] - times[i])


@njit(cache=True)
def move_time_at(us: np.ndarray, vs: np.ndarray, scale: float, i: int, j: int, w: float, x: int, y: int, row: int,
                 vg: float, cell: float) -> float:
    """move_time with the currents of a departure time: snapshots i and j of us, vs[time, y, x] blended by w
    (m/s = value × scale).

    One float snapshot (i = j, w = 0, scale 1) gives exactly move_time: ((1 − 0)·u + 0·u)·1 is u to the last bit.
    """
    ex = EX[row]
    ey = EY[row]
    total = 0.0
    for p in range(PIECES[row]):
        cx = x + PIECE_OX[row, p]
        cy = y + PIECE_OY[row, p]
        cu = ((1.0 - w) * us[i, cy, cx] + w * us[j, cy, cx]) * scale
        cv = ((1.0 - w) * vs[i, cy, cx] + w * vs[j, cy, cx]) * scale
        speed = ground_speed(cu, cv, ex, ey, vg)
        if speed <= 0.0:
            return -1.0
        total += PIECE_LEN[row, p] * cell / speed
    return total


@ahead_of_time("f8[::1](f4[:,:,::1], f4[:,:,::1], f8, f8[::1], f8, b1[:,::1], i8[:,::1], i8, i8, f8, f8)")
@njit(cache=True)
def path_step_times(us: np.ndarray, vs: np.ndarray, scale: float, times: np.ndarray, depart: float, water: np.ndarray,
                    cells: np.ndarray, first: int, count: int, vg: float, cell: float) -> np.ndarray:
    """Time of each step of a cell path on table rows first .. first + count, each step flown with the currents
    of the time it departs (the path departs at `depart`); NaN where a step is not one of those moves or cannot be
    made, and every later step then too."""
    n = cells.shape[0] - 1
    out = np.full(max(n, 0), np.nan)
    t_now = depart
    for s in range(n):
        x, y = cells[s, 0], cells[s, 1]
        dx = cells[s + 1, 0] - x
        dy = cells[s + 1, 1] - y
        t = -1.0
        for row in range(first, first + count):
            if DX[row] == dx and DY[row] == dy:
                if move_allowed(water, x, y, row):
                    i, j, w = bracket(times, t_now)
                    t = move_time_at(us, vs, scale, i, j, w, x, y, row, vg, cell)
                break
        if t < 0.0:
            if times.size > 1:
                break  # the later steps' departure times are unknown
            continue
        out[s] = t
        t_now += t
    return out
