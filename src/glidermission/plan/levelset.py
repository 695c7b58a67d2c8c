"""The level-set planner: the earliest-arrival front of ẋ = Vg·(cos θ, sin θ) + c(x, t) from the start, any
heading (Lolla et al. 2012-2014), and the optimal route backtracked from the goal along the arrival-time gradient.

The front is the zero level of φ, moved by φ_t + Vg·|∇φ| + c·∇φ = 0 (Godunov upwinding for the normal motion,
upwinding for the advection, second-order ENO differences and two-stage TVD Runge-Kutta steps at CFL 0.5), in a
band that follows it: φ is held at BAND cells ahead of the front and left alone BAND cells behind it, so only the
band moves (compiled), and every REINIT steps φ is made the distance from the front again (plan/front_scheme.py),
which keeps the band BAND cells wide. It starts as the disk the vehicle reaches, carried by the current at the
start (exact while the current over the disk is that one, in time too; at least SMALLEST cells where land allows);
land, water too shallow to glide and the grid's edge are walls that the front slides along (so where a current
stronger than the vehicle presses onto one, the front is ahead of any route that can be flown). A cell's
arrival time is when φ crosses zero there (linear within the step). The route comes back down the arrival times
(plan/backtrack.py) and is timed in the continuous model like any other.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import PlanningError
from ..ocean.gridmap import GridMap
from .cellpath import currents
from .front_scheme import rate, reinit, water_mask
from .spec import PlannerSpec, Search
from .velocity import bracket

BAND = 4.0  # cells of φ kept either side of the front
CFL = 0.5
DISK = 6.0  # cells: the radius the front starts at (less where land is nearer or the current changes)
SMALLEST = 2.0  # cells: the least radius it starts at where land allows, however the current changes
UNIFORM = 0.05  # of Vg: how far the current over the starting disk may differ from that at the start
QUIET = 400  # steps without a newly reached cell: the front has stopped
AFTER = 50  # steps past the goal for the water around it (at the edge of the reachable cone some never is)
REINIT = 8  # steps between reinitialisations of φ to the distance from the front
MAX_CELLS = 25_000_000  # φ, the arrival times and the band: about 40 bytes a cell


@njit(cache=True)
def _done(arrival, glidable, gx, gy):
    """The goal and the water around it are reached: the gradient there is known."""
    ny, nx = arrival.shape
    for dy in range(-1, 2):
        for dx in range(-1, 2):
            x, y = gx + dx, gy + dy
            if 0 <= x < nx and 0 <= y < ny and glidable[y, x] and not math.isfinite(arrival[y, x]):
                return False
    return True


@njit(cache=True)
def _march(us, vs, scale, times, glidable, cell, vg, phi, arrival, t0, gx, gy, fast):
    """Move the front from t0 until the goal is reached or the front stops; return the steps taken."""
    ny, nx = phi.shape
    band = BAND * cell
    settled = -band + 0.05 * cell
    per = 1.0 / cell
    wx = np.empty(ny * nx, dtype=np.int32)  # the band's cells, x and y
    wy = np.empty(ny * nx, dtype=np.int32)
    nextx, nexty = np.empty(ny * nx, dtype=np.int32), np.empty(ny * nx, dtype=np.int32)  # the next step's
    new = np.empty(ny * nx)
    stamp = np.full((ny, nx), -1, dtype=np.int32)
    count = 0
    for y in range(ny):
        for x in range(nx):
            if glidable[y, x] and -band < phi[y, x] < band:
                wx[count], wy[count] = x, y
                count += 1
    t = t0
    quiet = 0
    step = 0
    after = 0
    half = phi.copy()  # the first stage of each step (Heun's two-stage TVD Runge-Kutta)
    while count > 0 and quiet < QUIET:
        local = 0.0  # the step the band allows: CFL for the fastest current in it (|u| + |v|, at any time)
        for k in range(count):
            local = max(local, fast[wy[k], wx[k]])
        dt = CFL * cell / (local + math.sqrt(2.0) * vg)
        i, j, w = bracket(times, t)
        for k in range(count):
            new[k] = phi[wy[k], wx[k]] - dt * rate(phi, glidable, us, vs, scale, i, j, w, wx[k], wy[k], vg, per)
        for k in range(count):
            half[wy[k], wx[k]] = new[k]
        i, j, w = bracket(times, t + dt)
        for k in range(count):
            y, x = wy[k], wx[k]
            new[k] = 0.5 * (phi[y, x] + half[y, x] - dt * rate(half, glidable, us, vs, scale, i, j, w, x, y, vg,
                                                                 per))
        reached = 0
        for k in range(count):
            y, x = wy[k], wx[k]
            a, b = phi[y, x], min(new[k], band)
            if a > 0.0 >= b and not math.isfinite(arrival[y, x]):
                arrival[y, x] = t + dt * a / (a - b)
                reached += 1
            if b <= settled:
                b = -band  # behind the front φ only settles toward its neighbours: put it past them, done
            phi[y, x] = b
            half[y, x] = b
        step += 1
        t += dt
        if step % REINIT == 0:
            order = np.argsort(wy[:count] * nx + wx[:count])  # the band in memory order again, as it drifts from it
            wx[:count], wy[:count] = wx[:count][order], wy[:count][order]
            reinit(phi, half, glidable, wx, wy, count, new, cell, band)
            for k in range(count):
                half[wy[k], wx[k]] = phi[wy[k], wx[k]]
        quiet = 0 if reached else quiet + 1
        if math.isfinite(arrival[gy, gx]):
            after += 1
            if after > AFTER or _done(arrival, glidable, gx, gy):
                break
        size = 0
        for k in range(count):
            y, x = wy[k], wx[k]
            if not -band < phi[y, x] < band:
                continue  # well behind the front (done), or ahead of it, where only its neighbours move it
            for d in range(5):
                xx = x + (0, 1, -1, 0, 0)[d]
                yy = y + (0, 0, 0, 1, -1)[d]
                if (0 <= xx < nx and 0 <= yy < ny and glidable[yy, xx] and phi[yy, xx] > -band
                        and stamp[yy, xx] != step):
                    stamp[yy, xx] = step
                    nextx[size], nexty[size] = xx, yy
                    size += 1
        wx, nextx = nextx, wx
        wy, nexty = nexty, wy
        count = size
    return step


def _carried(us, vs, scale, times, start: tuple[int, int], depart_s: float, t: np.ndarray) -> np.ndarray:
    """C(t) = ∫ c dt from the departure, (len(t), 2) metres: how far the current at the start carries the vehicle
    (trapezoids on the times `t`, ascending from 0)."""
    sx, sy = start
    c = np.empty((len(t), 2))
    for k, when in enumerate(t):
        i, j, w = bracket(times, depart_s + when)
        c[k] = (1 - w) * us[i, sy, sx] + w * us[j, sy, sx], (1 - w) * vs[i, sy, sx] + w * vs[j, sy, sx]
    c *= scale
    out = np.zeros((len(t), 2))
    out[1:] = np.cumsum(0.5 * (c[1:] + c[:-1]) * np.diff(t)[:, None], axis=0)
    return out


def _first_arrival(carried: np.ndarray, t: np.ndarray, d: np.ndarray, vg: float) -> np.ndarray:
    """The earliest t with |d − C(t)| = Vg·t (the current at the start, wherever the vehicle is; offsets d (…, 2)),
    linear between the times `t`; inf where none within them."""
    gap = np.hypot(d[..., None, 0] - carried[:, 0], d[..., None, 1] - carried[:, 1]) - vg * t  # (…, len(t))
    inside = gap <= 0
    k = np.argmax(inside, axis=-1)
    found = inside.any(axis=-1)
    k0 = np.maximum(k - 1, 0)
    g0, g1 = np.take_along_axis(gap, k0[..., None], -1)[..., 0], np.take_along_axis(gap, k[..., None], -1)[..., 0]
    share = np.where(k > 0, g0 / np.where(g0 - g1 > 0, g0 - g1, 1.0), 0.0)
    return np.where(found, t[k0] + share * (t[k] - t[k0]), np.inf)


def arrival_times(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float, depart_s: float
                  ) -> tuple[np.ndarray, float]:
    """Seconds after `depart_s` at which the front from the start reaches each cell (inf: not reached), and when
    the front starts (as the disk reached by then: exact where the current over it is as at the start)."""
    if grid.rows * grid.cols > MAX_CELLS:
        raise PlanningError(f"the level-set planner holds its front in memory for at most {MAX_CELLS:,} cells; this "
                            f"grid has {grid.rows * grid.cols:,}: use a coarser --cell-size or --algorithm astar")
    us, vs, scale, times = currents(grid)
    sx, sy = start
    c0 = _carried(us, vs, scale, times, start, depart_s, np.array([0.0, 1.0]))[1]  # the current at the start
    cell = grid.cell_size_m
    yy, xx = np.mgrid[0:grid.rows, 0:grid.cols]
    offsets = np.stack([(xx - sx) * cell, (yy - sy) * cell], axis=-1).astype(np.float64)
    walls = np.hypot(*(offsets[~grid.glidable] / cell).T).min() if (~grid.glidable).any() else np.inf  # land
    room = min(DISK, 0.25 * math.hypot(goal[0] - sx, goal[1] - sy), (walls - 1.0) / (1.0 + math.hypot(*c0) / speed))
    i, j, w = bracket(times, depart_s)
    cu = ((1 - w) * us[i] + w * us[j]) * scale
    cv = ((1 - w) * vs[i] + w * vs[j]) * scale
    distance = np.hypot(offsets[..., 0], offsets[..., 1]) / cell
    varies = np.where(grid.glidable, np.hypot(cu - c0[0], cv - c0[1]), 0.0) > UNIFORM * speed
    uniform = distance[varies].min() / (1.0 + math.hypot(*c0) / speed) if varies.any() else room
    # the disk is exact where the current over it is as at the start; but one the grid hardly resolves starts the
    # front worse than a current varying over it does; the disk and the water swept on the way to it clear of land
    r0 = max(min(room, max(uniform, SMALLEST)), 0.5) * cell
    t0 = r0 / speed
    steps = np.linspace(0.0, t0, 65)
    carried = _carried(us, vs, scale, times, start, depart_s, steps)
    centre = carried[-1]
    phi = np.hypot(offsets[..., 0] - centre[0], offsets[..., 1] - centre[1]) - r0
    phi = np.minimum(np.where(grid.glidable, phi, BAND * cell), BAND * cell)
    reach = int(math.ceil((r0 + np.hypot(*carried.T).max()) / cell)) + 1  # the cells the disk sweeps, at most
    box = (slice(max(sy - reach, 0), sy + reach + 1), slice(max(sx - reach, 0), sx + reach + 1))
    arrival = np.full(grid.shape, np.inf)
    first = _first_arrival(carried, steps, offsets[box], speed)
    arrival[box] = np.where(grid.glidable[box], depart_s + first, np.inf)
    fast = np.where(grid.glidable, (np.abs(us).max(axis=0).astype(np.float64) + np.abs(vs).max(axis=0)) * scale, 0.0)
    _march(us, vs, scale, times, water_mask(grid.glidable), cell, speed, phi, arrival, depart_s + t0, goal[0], goal[1],
           fast)
    return arrival - depart_s, t0


def search(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float, spec: PlannerSpec,
           depart_s: float) -> Search:
    """The front from the start, and the route backtracked from the goal down its arrival-time gradient."""
    from .backtrack import route
    from .continuous import segment_cells

    arrival, exact = arrival_times(grid, start, goal, speed, depart_s)
    reached = int(np.isfinite(arrival).sum())
    if not np.isfinite(arrival[goal[1], goal[0]]):
        return Search(cells=None, expanded=reached)
    found = route(grid, arrival + depart_s, exact + depart_s, start, goal, speed, depart_s)
    if found is None:
        return Search(cells=None, expanded=reached)
    px, py = found
    cell = grid.cell_size_m
    fx, fy = (px - grid.x[0]) / cell, (py - grid.y[0]) / cell
    cells = np.concatenate([segment_cells(grid.rows, grid.cols, fx[k], fy[k], fx[k + 1], fy[k + 1])
                            for k in range(px.size - 1)])
    cells = cells[np.concatenate([[True], np.any(np.diff(cells, axis=0) != 0, axis=1)])]
    return Search(cells=cells, expanded=reached, line=(px, py), front_s=float(arrival[goal[1], goal[0]]))


def warm_up() -> None:
    """Load the compiled kernels once so that planner timings exclude loading them."""
    glidable = np.ones((3, 3), dtype=np.uint8)
    for z in (np.zeros((1, 3, 3), dtype=np.float32), np.zeros((1, 3, 3), dtype=np.int16)):
        phi = np.full((3, 3), 1.0)
        phi[1, 1] = -1.0
        _march(z, z, 1.0, np.zeros(1), glidable, 1.0, 1.0, phi, np.full((3, 3), np.inf), 0.0, 2, 2, np.zeros((3, 3)))
