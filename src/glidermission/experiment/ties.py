"""The traditional A*'s candidates: every shortest-distance route between two cells, and the travel times they give.

A distance-only planner returns one of possibly many routes of equal length, chosen by its tie-breaking; their
travel times in the currents differ. Counting them all (a DAG of the moves on some shortest route) shows how much
of a Table 1 comparison is the tie-break and not the method.
"""

from __future__ import annotations

import numpy as np

from ..ocean.gridmap import GridMap
from ..plan.moves import neighbourhood
from ..plan.neural import edge_times, move_times
from .reference import move_graph
from .results import Ties


def shortest_distance_ties(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float,
                           neighbours: int = 8) -> Ties:
    """How many shortest-distance routes there are, how many the currents let through, and their time range."""
    from scipy.sparse.csgraph import dijkstra

    moves = neighbourhood(neighbours)
    zero = np.zeros(grid.shape, dtype=grid.u.dtype)
    length = edge_times(zero, zero, grid.glidable, moves.first, moves.count, 1.0, grid.cell_size_m)  # metres
    time = move_times(grid, moves, speed)
    ny, nx = grid.shape
    s, g = start[1] * nx + start[0], goal[1] * nx + goal[0]
    graph = move_graph(length, moves, grid.shape)
    from_start = dijkstra(graph, directed=True, indices=s)
    to_goal = dijkstra(graph.T.tocsr(), directed=True, indices=g)
    best = from_start[g]
    if not np.isfinite(best):
        return Ties(routes=0, feasible=0, min_s=None, max_s=None, distance_km=None)
    tol = 1e-9 * max(best, 1.0)
    routes = np.zeros(ny * nx, dtype=object)  # exact counts (they can outgrow int64 on large open maps)
    feasible = np.zeros(ny * nx, dtype=object)
    low = np.full(ny * nx, np.inf)
    high = np.full(ny * nx, -np.inf)
    routes[s] = feasible[s] = 1
    low[s] = high[s] = 0.0
    on_route = np.flatnonzero(np.abs(from_start + to_goal - best) <= tol)
    for a in on_route[np.argsort(from_start[on_route])]:
        ay, ax = divmod(int(a), nx)
        for k in range(moves.count):
            step = length[k, ay, ax]
            if step < 0:
                continue
            b = (ay + moves.dy[k]) * nx + ax + moves.dx[k]
            if abs(from_start[a] + step + to_goal[b] - best) > tol:
                continue
            routes[b] += routes[a]
            t = time[k, ay, ax]
            if t >= 0 and feasible[a]:
                feasible[b] += feasible[a]
                low[b] = min(low[b], low[a] + t)
                high[b] = max(high[b], high[a] + t)
    ok = feasible[g] > 0
    return Ties(routes=int(routes[g]), feasible=int(feasible[g]), min_s=float(low[g]) if ok else None,
                max_s=float(high[g]) if ok else None, distance_km=float(best) / 1000)
