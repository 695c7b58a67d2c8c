"""The least a move costs near a cell (plan/move_bounds.py) against every edge of the independent graph, and A*
passing over moves by it against scipy's Dijkstra, on maps of several blocks a side with a narrow strong jet: the
bound near the jet is the jet's, away from it far above the bound anywhere."""

from __future__ import annotations

import numpy as np
import oracle
import pytest
from conftest import make_grid

from glidermission.plan import PlannerSpec, plan_path
from glidermission.plan.heuristic import move_costs
from glidermission.plan.move_bounds import BLOCK, move_bounds
from glidermission.plan.moves import neighbourhood

SPEED = 0.4


def jet_map(seed: int, ny: int = 230, nx: int = 170, ratio: float = 2.5, islands: float = 0.05):
    """An eastward jet of ratio·Vg meandering across the map, weak eddies beside it, random islands."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:ny, 0:nx]
    axis = ny * rng.uniform(0.4, 0.6) + 6.0 * np.sin(xx / rng.uniform(12.0, 25.0))
    u = ratio * SPEED * np.exp(-(((yy - axis) / 5.0) ** 2)) + 0.2 * SPEED * np.cos(yy / 7.0)
    v = 0.25 * SPEED * np.sin(xx / 9.0 + rng.uniform(0, 6)) * np.cos(yy / 11.0)
    depth = rng.uniform(50, 3000, (ny, nx))
    depth[rng.random((ny, nx)) < islands] = -10.0
    return u, v, depth


def edges(u, v, depth, neighbours):
    if neighbours == 8:
        return oracle.edges(u, v, depth, SPEED, 1000.0)
    return oracle.piecewise_edges(u, v, depth, SPEED, 1000.0, neighbours)


@pytest.mark.parametrize("neighbours", [8, 16, 32])
def test_no_move_costs_less_than_its_bound_near_the_cell_it_leaves(neighbours):
    u, v, depth = jet_map(1)
    grid = make_grid(u, v, depth)
    u, v = grid.u, grid.v  # the currents as the map keeps them (float32)
    moves = neighbourhood(neighbours)
    bounds = move_bounds(grid, moves, SPEED, True)
    lower, block, anywhere = bounds.near, bounds.block, bounds.anywhere
    assert block == BLOCK and lower.shape == (-(-230 // BLOCK), -(-170 // BLOCK), neighbours)
    # the bound anywhere, from the blocks, is the heuristic's own pass over the whole map
    assert anywhere == pytest.approx(move_costs(grid, moves, SPEED, True), rel=1e-12)
    nx = depth.shape[1]
    s, t, w = edges(u, v, depth, neighbours)
    sx, sy = s % nx, s // nx
    k = {(int(a), int(b)): i for i, (a, b) in enumerate(zip(moves.dx, moves.dy))}
    row = np.array([k[(int(a), int(b))] for a, b in zip(t % nx - sx, t // nx - sy)])
    bound = lower[sy // block, sx // block, row]
    assert np.all(w >= bound)
    assert np.all(w >= anywhere[row] * (1 - 1e-9))
    tight = w / bound  # within a block's reach of the cheapest edge of its kind: a bound, not merely a number
    best = np.full(lower.shape, np.inf)
    np.minimum.at(best, (sy // block, sx // block, row), tight)
    assert np.median(best[np.isfinite(best)]) < 1.5
    with_jet = moves.ex > 0.9  # the moves the jet speeds up most: away from it far dearer than in it
    assert np.median(lower[..., with_jet] / (anywhere[with_jet] * (1 - 1e-9))) > 2.0


@pytest.mark.parametrize(("seed", "neighbours"), [(2, 8), (3, 16), (4, 32), (5, 32)])
def test_astar_passing_over_moves_by_the_near_bound_stays_exact(seed, neighbours):
    u, v, depth = jet_map(seed)
    water = np.argwhere(depth > 0)
    start = tuple(int(c) for c in water[np.argmin(water[:, 0] + water[:, 1])][::-1])
    goal = tuple(int(c) for c in water[np.argmax(water[:, 0] + water[:, 1])][::-1])
    grid = make_grid(u, v, depth)
    u, v = grid.u, grid.v
    best = oracle.solve_n(u, v, depth, SPEED, 1000.0, start, goal, neighbours)
    assert np.isfinite(best)
    path = plan_path(grid, start, goal, SPEED, PlannerSpec("astar", neighbours=neighbours))
    assert path.graph_time_s == pytest.approx(best, rel=1e-9)
    assert oracle.path_cost_n(u, v, depth, SPEED, 1000.0, path.cells, neighbours) == pytest.approx(best, rel=1e-9)
