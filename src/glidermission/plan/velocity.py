"""The paper's velocity model (eqs. 5-12): ground speed along a move through a current.

The vehicle holds a through-water velocity of magnitude Vg; the current Vc adds to it. To make good
the direction e, the ground speed V solves V² − 2(Vc·e)V + |Vc|² − Vg² = 0; the larger positive
root is taken and no positive real root means the move cannot be made.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# The eight moves, counter-clockwise from east (the paper's θ_all = 0°, 45°, …, 315°).
MOVE_DX = np.array([1, 1, 0, -1, -1, -1, 0, 1], dtype=np.int64)
MOVE_DY = np.array([0, 1, 1, 1, 0, -1, -1, -1], dtype=np.int64)
MOVE_LEN = np.hypot(MOVE_DX, MOVE_DY).astype(np.float64)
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
def move_allowed(water: np.ndarray, x: int, y: int, k: int) -> bool:
    """A move stays on the grid, ends in water and cuts no corner past land."""
    ny, nx = water.shape
    dx = MOVE_DX[k]
    dy = MOVE_DY[k]
    tx = x + dx
    ty = y + dy
    if tx < 0 or ty < 0 or tx >= nx or ty >= ny or not water[ty, tx]:
        return False
    if dx != 0 and dy != 0:
        return water[y, tx] and water[ty, x]
    return True


@njit(cache=True)
def move_time(u: np.ndarray, v: np.ndarray, x: int, y: int, k: int, vg: float, cell: float) -> float:
    """Travel time of move k from cell (x, y) with the current of the origin cell; -1.0 if infeasible."""
    length = MOVE_LEN[k]
    speed = ground_speed(u[y, x], v[y, x], MOVE_DX[k] / length, MOVE_DY[k] / length, vg)
    if speed <= 0.0:
        return -1.0
    return cell * length / speed


def through_water_heading(u: float, v: float, ex: float, ey: float, vg: float) -> float:
    """Heading (degrees clockwise from north) to hold so that Vg plus the current points along e.

    Raises ValueError when the current makes the direction unreachable.
    """
    speed = ground_speed(u, v, ex, ey, vg)
    if speed <= 0.0:
        raise ValueError("direction not reachable against this current")
    return compass_deg(speed * ex - u, speed * ey - v)


def compass_deg(east: float, north: float) -> float:
    """Direction of a vector in degrees clockwise from north, in [0, 360)."""
    angle = float(np.degrees(np.arctan2(east, north)) % 360.0)
    return 0.0 if angle >= 360.0 else angle


def course_deg(ex: float, ey: float) -> float:
    """Ground-track direction of (ex, ey) in degrees clockwise from north."""
    return compass_deg(ex, ey)


@njit(cache=True)
def path_step_times(u: np.ndarray, v: np.ndarray, cells: np.ndarray, vg: float, cell: float) -> np.ndarray:
    """Time of each step of a cell path under the model; NaN where a step cannot be travelled."""
    n = cells.shape[0] - 1
    out = np.empty(max(n, 0))
    for i in range(n):
        x, y = cells[i, 0], cells[i, 1]
        dx = cells[i + 1, 0] - x
        dy = cells[i + 1, 1] - y
        length = math.hypot(dx, dy)
        speed = ground_speed(u[y, x], v[y, x], dx / length, dy / length, vg)
        out[i] = cell * length / speed if speed > 0.0 else np.nan
    return out
