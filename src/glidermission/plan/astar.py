"""A* on the 8-connected grid with the paper's velocity model: the improved (time-cost) planner.

The same search with distance as the cost is the traditional A* (astar_distance.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..ocean.gridmap import GridMap
from .heap import heap_pop, heap_push
from .spec import PlannerSpec, Search
from .velocity import MOVE_DX, MOVE_DY, MOVE_LEN, move_allowed, move_time


@njit(cache=True)
def astar_kernel(u: np.ndarray, v: np.ndarray, water: np.ndarray, start: int, goal: int, vg: float,
                 cell: float, by_time: bool, h_scale: float) -> tuple[np.ndarray, int]:
    """Search from start to goal (flat indices); return the predecessor array and the expansion count.

    Cost is travel time when ``by_time`` (infeasible moves skipped), else distance. The heuristic is
    ``h_scale · d(n, goal)`` in cells, admissible and consistent for either cost.
    """
    ny, nx = water.shape
    n = nx * ny
    g = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    closed = np.zeros(n, dtype=np.bool_)
    cap = 1024
    keys = np.empty(cap)
    items = np.empty(cap, dtype=np.int64)
    gx = goal % nx
    gy = goal // nx
    g[start] = 0.0
    size = heap_push(keys, items, 0, 0.0, start)
    expanded = 0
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
        for k in range(8):
            if not move_allowed(water, x, y, k):
                continue
            m = node + MOVE_DY[k] * nx + MOVE_DX[k]
            if closed[m]:
                continue
            if by_time:
                cost = move_time(u, v, x, y, k, vg, cell)
                if cost < 0.0:
                    continue
            else:
                cost = cell * MOVE_LEN[k]
            candidate = g[node] + cost
            if candidate < g[m]:
                g[m] = candidate
                parent[m] = node
                if size == cap:
                    cap *= 2
                    keys = np.concatenate((keys, np.empty(cap - size)))
                    items = np.concatenate((items, np.empty(cap - size, dtype=np.int64)))
                mx = m % nx
                my = m // nx
                size = heap_push(keys, items, size, candidate + h_scale * math.hypot(mx - gx, my - gy), m)
    return parent, expanded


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
    z = np.zeros((2, 2))
    astar_kernel(z, z, np.ones((2, 2), dtype=np.bool_), 0, 3, 1.0, 1.0, True, 1.0)
    walk_parents(np.array([-1, 0, 0, 0]), 0, 3)


def run_astar(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float, by_time: bool) -> Search:
    """A* by time (heuristic: distance at the best speed any move can have) or by distance."""
    water = grid.water
    nx = grid.cols
    s = start[1] * nx + start[0]
    g = goal[1] * nx + goal[0]
    h_scale = grid.cell_size_m / (grid.max_current() + speed) if by_time else grid.cell_size_m
    parent, expanded = astar_kernel(np.nan_to_num(grid.u), np.nan_to_num(grid.v), water, s, g, speed,
                                    grid.cell_size_m, by_time, h_scale)
    if s != g and parent[g] < 0:
        return Search(None, int(expanded))
    chain = walk_parents(parent, s, g)
    return Search(np.stack([chain % nx, chain // nx], axis=1), int(expanded))


def search(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float, spec: PlannerSpec) -> Search:
    return run_astar(grid, start, goal, speed, by_time=True)
