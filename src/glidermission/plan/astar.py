"""A* with the paper's velocity model on any move set: the improved (time-cost) planner.

The same search with distance as the cost is the traditional A* (astar_distance.py). The heuristic is the
duality bound of heuristic.py; the search is exactly optimal with it.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..ahead_of_time import ahead_of_time
from ..ocean.gridmap import GridMap
from .cellpath import currents
from .heap import heap_pop, heap_push
from .heuristic import vertices
from .move_bounds import move_bounds
from .move_bounds import warm_up as warm_up_bounds
from .moves import DX, DY, LENGTH, neighbourhood
from .spec import PlannerSpec, Search
from .velocity import bracket, move_allowed, move_time, move_time_at


@njit(cache=True)
def _h(hx: np.ndarray, hy: np.ndarray, dx: float, dy: float) -> float:
    best = 0.0
    for i in range(hx.size):
        value = hx[i] * dx + hy[i] * dy
        if value > best:
            best = value
    return best


_GRID = "f8, f8[::1], f8, b1[:,::1], i8, i8, f8, f8, b1, f8[::1], f8[::1], f8[:,:,::1], i8, i8, i8)"


@ahead_of_time("Tuple((i4[::1], i8))(f4[:,:,::1], f4[:,:,::1], " + _GRID,  # static currents
               "Tuple((i4[::1], i8))(i2[:,:,::1], i2[:,:,::1], " + _GRID)  # a packed forecast series
@njit(cache=True)
def astar_kernel(us: np.ndarray, vs: np.ndarray, scale: float, times: np.ndarray, depart: float, water: np.ndarray,
                 start: int,
                 goal: int, vg: float, cell: float, by_time: bool, hx: np.ndarray, hy: np.ndarray, lower: np.ndarray,
                 block: int, first: int, count: int) -> tuple[np.ndarray, int]:
    """Search from start to goal (flat indices); return the predecessor array and the expansion count.

    Cost is travel time when ``by_time`` (infeasible moves skipped), else distance; the heuristic is
    max over the vertices (hx, hy) of their dot product with the displacement to the goal, in cells.
    By time it is label-setting on arrival time: a node's label is its earliest arrival (from `depart`), and
    each move out of it is flown with the currents of that time (us, vs[time, y, x] at `times`). lower[by, bx, k]
    bounds move k's cost from the cells of block (y // block, x // block), at any time (move_bounds.py): a move
    that could not better its cell's label even at that cost is passed over before its cost is worked out. One float
    snapshot is read as it is, not blended with itself (the same costs to the last bit; 10-20 % of the search).
    """
    ny, nx = water.shape
    n = nx * ny
    g = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int32)  # grids are at most ocean.gridmap.MAX_CELLS
    closed = np.zeros(n, dtype=np.bool_)
    cap = 1024
    keys = np.empty(cap)
    items = np.empty(cap, dtype=np.int64)
    gx = goal % nx
    gy = goal // nx
    g[start] = depart
    size = heap_push(keys, items, 0, depart, start)
    expanded = 0
    static = times.size == 1 and scale == 1.0
    u0 = us[0]
    v0 = vs[0]
    while size > 0:
        node = items[0]
        size = heap_pop(keys, items, size)
        if closed[node]:
            continue
        closed[node] = True
        expanded += 1
        if node == goal:
            break
        x = node % nx
        y = node // nx
        near = lower[y // block, x // block]
        here = g[node]
        i, j, w = bracket(times, here)
        for row in range(first, first + count):
            mx = x + DX[row]
            my = y + DY[row]
            if mx < 0 or my < 0 or mx >= nx or my >= ny:
                continue
            m = my * nx + mx
            if closed[m] or g[m] <= here + near[row - first]:  # one look each, before the cells the move needs
                continue
            if not move_allowed(water, x, y, row):
                continue
            if by_time:
                cost = move_time(u0, v0, x, y, row, vg, cell) if static else \
                    move_time_at(us, vs, scale, i, j, w, x, y, row, vg, cell)
                if cost < 0.0:
                    continue
            else:
                cost = cell * LENGTH[row]
            candidate = here + cost
            if candidate < g[m]:
                g[m] = candidate
                parent[m] = node
                if size == cap:
                    cap *= 2
                    keys = np.concatenate((keys, np.empty(cap - size)))
                    items = np.concatenate((items, np.empty(cap - size, dtype=np.int64)))
                size = heap_push(keys, items, size, candidate + _h(hx, hy, gx - mx, gy - my), m)
    return parent, expanded


@ahead_of_time("i8[::1](i4[::1], i8, i8)")
@njit(cache=True)
def walk_parents(parent: np.ndarray, start: int, goal: int) -> np.ndarray:
    """Flat indices from start to goal by following predecessors back from the goal."""
    count = 1
    node = goal
    while node != start:
        node = parent[node]
        count += 1
    out = np.empty(count, dtype=np.int64)
    node = goal
    for i in range(count - 1, -1, -1):
        out[i] = node
        if i > 0:
            node = parent[node]
    return out


def warm_up() -> None:
    """Load the compiled kernels once so that planner timings exclude loading them."""
    h = np.zeros(1)
    for kept in (np.float32, np.int16):  # a static grid's currents and a packed forecast series
        z = np.zeros((1, 2, 2), dtype=kept)
        astar_kernel(z, z, 1.0, h, 0.0, np.ones((2, 2), dtype=np.bool_), 0, 3, 1.0, 1.0, True, h, h,
                     np.zeros((1, 1, 8)), 2, 0, 8)
    walk_parents(np.array([-1, 0, 0, 0], dtype=np.int32), 0, 3)
    warm_up_bounds()


def run_astar(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float, by_time: bool,
              neighbours: int, depart_s: float = 0.0) -> Search:
    """A* by time (time-dependent where the currents change) or by distance on the given move set."""
    moves = neighbourhood(neighbours)
    water = grid.glidable
    nx = grid.cols
    s = start[1] * nx + start[0]
    g = goal[1] * nx + goal[0]
    bounds = move_bounds(grid, moves, speed, by_time)
    hx, hy = vertices(moves, bounds.anywhere)
    us, vs, scale, times = currents(grid)
    parent, expanded = astar_kernel(us, vs, scale, times, depart_s, water, s, g, speed, grid.cell_size_m, by_time,
                                    hx, hy, bounds.near, bounds.block, moves.first, moves.count)
    if s != g and parent[g] < 0:
        return Search(None, int(expanded))
    chain = walk_parents(parent, s, g)
    return Search(np.stack([chain % nx, chain // nx], axis=1), int(expanded))


def search(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float, spec: PlannerSpec,
           depart_s: float = 0.0) -> Search:
    """The planner's search from start to goal: the cells and its effort."""
    return run_astar(grid, start, goal, speed, by_time=True, neighbours=spec.neighbours, depart_s=depart_s)
