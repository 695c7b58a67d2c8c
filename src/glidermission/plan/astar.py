"""A* on the 8-connected grid: the improved (time-cost) variant and the traditional (distance) one."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .velocity import MOVE_DX, MOVE_DY, MOVE_LEN, move_allowed, move_time


@njit(cache=True)
def _heap_push(keys: np.ndarray, items: np.ndarray, size: int, key: float, item: int) -> int:
    i = size
    keys[i] = key
    items[i] = item
    while i > 0:
        parent = (i - 1) >> 1
        if keys[parent] <= keys[i]:
            break
        keys[parent], keys[i] = keys[i], keys[parent]
        items[parent], items[i] = items[i], items[parent]
        i = parent
    return size + 1


@njit(cache=True)
def _heap_pop(keys: np.ndarray, items: np.ndarray, size: int) -> int:
    """Remove the root (read it before calling); return the new size."""
    size -= 1
    keys[0] = keys[size]
    items[0] = items[size]
    i = 0
    while True:
        left = 2 * i + 1
        if left >= size:
            break
        child = left
        if left + 1 < size and keys[left + 1] < keys[left]:
            child = left + 1
        if keys[i] <= keys[child]:
            break
        keys[child], keys[i] = keys[i], keys[child]
        items[child], items[i] = items[i], items[child]
        i = child
    return size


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
    size = _heap_push(keys, items, 0, 0.0, start)
    expanded = 0
    while size > 0:
        node = items[0]
        size = _heap_pop(keys, items, size)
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
                size = _heap_push(keys, items, size, candidate + h_scale * math.hypot(mx - gx, my - gy), m)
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
