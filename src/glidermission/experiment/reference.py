"""scipy's Dijkstra on the planners' own graph: the reference line for planning times and optima."""

from __future__ import annotations

import time

import numpy as np

from ..ocean.gridmap import GridMap
from ..plan.moves import neighbourhood
from ..plan.neural import edge_times


def dijkstra_time(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float,
                  neighbours: int = 8) -> tuple[float, float]:
    """(optimal travel time, seconds spent building the sparse graph and solving it)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    began = time.perf_counter()
    moves = neighbourhood(neighbours)
    t = edge_times(np.nan_to_num(grid.u), np.nan_to_num(grid.v), grid.water, moves.first, moves.count, speed,
                   grid.cell_size_m)
    ny, nx = grid.shape
    src, dst, w = [], [], []
    idx = np.arange(ny * nx).reshape(ny, nx)
    for k in range(moves.count):
        ok = t[k] >= 0
        ys, xs = np.nonzero(ok)
        src.append(idx[ys, xs])
        dst.append(idx[ys + moves.dy[k], xs + moves.dx[k]])
        w.append(t[k][ok])
    graph = csr_matrix((np.concatenate(w), (np.concatenate(src), np.concatenate(dst))), shape=(ny * nx, ny * nx))
    dist = dijkstra(graph, directed=True, indices=start[1] * nx + start[0])
    return float(dist[goal[1] * nx + goal[0]]), time.perf_counter() - began
