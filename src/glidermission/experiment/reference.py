"""scipy's Dijkstra on the planners' own graph: the reference line for planning times and optima."""

from __future__ import annotations

import time

import numpy as np

from ..ocean.gridmap import GridMap
from ..plan.moves import neighbourhood
from ..plan.neural import move_times


def move_graph(t: np.ndarray, moves, shape: tuple[int, int]):
    """The grid's moves as a sparse graph over row-major cell indices, weighted by `t` (a move < 0 is absent)."""
    from scipy.sparse import csr_matrix

    ny, nx = shape
    idx = np.arange(ny * nx).reshape(ny, nx)
    src, dst, w = [], [], []
    for k in range(moves.count):
        ys, xs = np.nonzero(t[k] >= 0)
        src.append(idx[ys, xs])
        dst.append(idx[ys + moves.dy[k], xs + moves.dx[k]])
        w.append(t[k][ys, xs])
    return csr_matrix((np.concatenate(w), (np.concatenate(src), np.concatenate(dst))), shape=(ny * nx, ny * nx))


def dijkstra_time(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float,
                  neighbours: int = 8) -> tuple[float, float]:
    """(optimal travel time, seconds spent building the sparse graph and solving it)."""
    from scipy.sparse.csgraph import dijkstra

    began = time.perf_counter()
    moves = neighbourhood(neighbours)
    t = move_times(grid, moves, speed)
    nx = grid.shape[1]
    graph = move_graph(t, moves, grid.shape)
    dist = dijkstra(graph, directed=True, indices=start[1] * nx + start[0])
    return float(dist[goal[1] * nx + goal[0]]), time.perf_counter() - began
