"""16 and 32 moves on the piecewise edge model: every planner against an independent Dijkstra, still-water
detours against the straight line, and travel planning on long moves."""

from __future__ import annotations

import math

import numpy as np
import oracle
import pytest
from conftest import make_grid, random_field

from glidermission.errors import PlanningError
from glidermission.plan import PlannerSpec, plan_path
from glidermission.plan.cellpath import inflection_indices
from glidermission.travel import GlideSettings, plan_mission

SPEED = 0.4
CASES = [(seed, n, ratio, islands) for n in (16, 32)
         for seed, (ratio, islands) in enumerate([(2.5, 0.0), (2.5, 0.1), (1.5, 0.2), (4.0, 0.05), (0.5, 0.3),
                                                  (1.2, 0.1)])]


def endpoints(rng, depth):
    water = np.argwhere(depth > 0)
    a, b = rng.choice(len(water), 2, replace=False)
    return tuple(int(c) for c in water[a][::-1]), tuple(int(c) for c in water[b][::-1])


@pytest.mark.parametrize(("seed", "neighbours", "ratio", "islands"), CASES)
def test_optimum_matches_an_independent_dijkstra(seed, neighbours, ratio, islands):
    rng = np.random.default_rng(1000 + seed)
    ny, nx = rng.integers(10, 36, 2)
    u, v, depth = random_field(rng, ny, nx, ratio, SPEED, islands, smooth=bool(seed % 2))
    start, goal = endpoints(rng, depth)
    grid = make_grid(u, v, depth)
    u, v = grid.u, grid.v  # the currents as the map keeps them (float32)
    best = oracle.solve_n(u, v, depth, SPEED, 1000.0, start, goal, neighbours)
    for algorithm in ("astar", "neural"):
        spec = PlannerSpec(algorithm, neighbours=neighbours)
        if not np.isfinite(best):
            with pytest.raises(PlanningError):
                plan_path(grid, start, goal, SPEED, spec)
            continue
        path = plan_path(grid, start, goal, SPEED, spec)
        assert path.graph_time_s == pytest.approx(best, rel=1e-9), algorithm
        # the path re-timed under the model equals the reported time
        assert oracle.path_cost_n(u, v, depth, SPEED, 1000.0, path.cells, neighbours) == pytest.approx(
            path.travel_time_s, rel=1e-9)


def test_most_random_cases_are_reachable():
    reachable = 0
    for seed, neighbours, ratio, islands in CASES:
        rng = np.random.default_rng(1000 + seed)
        ny, nx = rng.integers(10, 36, 2)
        u, v, depth = random_field(rng, ny, nx, ratio, SPEED, islands, smooth=bool(seed % 2))
        start, goal = endpoints(rng, depth)
        reachable += np.isfinite(oracle.solve_n(u, v, depth, SPEED, 1000.0, start, goal, neighbours))
    assert reachable >= len(CASES) // 2


@pytest.mark.parametrize("neighbours", [16, 32])
def test_distance_astar_is_shortest_on_the_move_set(neighbours):
    rng = np.random.default_rng(7)
    u, v, depth = random_field(rng, 25, 30, 1.0, SPEED, 0.15)
    start, goal = endpoints(rng, depth)
    best = oracle.solve_n(u, v, depth, SPEED, 1000.0, start, goal, neighbours, cost="distance")
    path = plan_path(make_grid(u, v, depth), start, goal, SPEED, PlannerSpec("astar-distance", neighbours=neighbours))
    assert path.distance_m == pytest.approx(best, rel=1e-9)


@pytest.mark.parametrize(("neighbours", "worst"), [(8, 1.0824), (16, 1.028), (32, 1.014)])
def test_still_water_detour_against_the_straight_line(neighbours, worst):
    n = 41
    grid = make_grid(np.zeros((n, n)), np.zeros((n, n)), np.full((n, n), 1000.0))
    rng = np.random.default_rng(5)
    ratios = []
    for _ in range(40):
        start = (int(rng.integers(0, n)), int(rng.integers(0, n)))
        goal = (int(rng.integers(0, n)), int(rng.integers(0, n)))
        if math.dist(start, goal) < 8:
            continue
        path = plan_path(grid, start, goal, 1.0, PlannerSpec("astar", neighbours=neighbours))
        ratios.append(path.travel_time_s / (1000.0 * math.dist(start, goal)))
    assert max(ratios) <= worst
    if neighbours > 8:
        assert max(ratios) > 1.0  # not the straight line everywhere: the check can fail


def test_eight_moves_stay_the_papers_model():
    """Piecewise 8 moves would time a step with both end cells; the paper's uses the origin's current only."""
    u = np.zeros((1, 3))
    u[0, 1] = 0.25  # a current in the middle cell only (exact in float32, as the map keeps it)
    grid = make_grid(u, np.zeros((1, 3)), np.full((1, 3), 100.0))
    paper = plan_path(grid, (0, 0), (2, 0), 0.3, PlannerSpec("astar", neighbours=8))
    assert paper.graph_time_s == pytest.approx(1000 / 0.3 + 1000 / 0.55, rel=1e-12)
    longer = plan_path(grid, (0, 0), (2, 0), 0.3, PlannerSpec("astar", neighbours=16))
    assert longer.graph_time_s == pytest.approx(500 / 0.3 + 1000 / 0.55 + 500 / 0.3, rel=1e-12)


def test_a_long_move_through_a_corner_needs_both_cells_beside_it():
    """(1, 3) passes exactly through the corner (0.5, 1.5): the cells (1, 1) and (0, 2) must be water."""
    depth = np.full((4, 2), 100.0)
    grid = make_grid(np.zeros((4, 2)), np.zeros((4, 2)), depth)
    open_water = plan_path(grid, (0, 0), (1, 3), 0.3, PlannerSpec("astar", neighbours=32))
    assert len(open_water.cells) == 2  # one move
    depth[2, 0] = -5.0  # land at (0, 2), beside the corner
    blocked = plan_path(make_grid(np.zeros((4, 2)), np.zeros((4, 2)), depth), (0, 0), (1, 3), 0.3,
                        PlannerSpec("astar", neighbours=32))
    assert len(blocked.cells) > 2


@pytest.mark.parametrize("neighbours", [16, 32])
def test_travel_planning_on_long_moves_keeps_every_dive_above_the_seabed(neighbours):
    rng = np.random.default_rng(40 + neighbours)
    u, v, _ = random_field(rng, 30, 40, 0.8, 0.3, 0.0)
    depth = rng.uniform(60.0, 1500.0, (30, 40))
    grid = make_grid(u, v, depth)
    path = plan_path(grid, (1, 1), (38, 28), 0.3, PlannerSpec("astar", neighbours=neighbours))
    steps = np.abs(np.diff(path.cells, axis=0)).max(axis=1)
    assert steps.max() >= 2  # long moves are used
    glide = GlideSettings(speed_mps=0.3, max_depth_m=600.0, bottom_clearance_m=25.0)
    mission = plan_mission(grid, path, glide)
    # a leg is a run of identical moves
    turns = inflection_indices(path.cells)
    for a, b in zip(turns[:-1], turns[1:]):
        assert len({tuple(s) for s in np.diff(path.cells[a:b + 1], axis=0)}) == 1
    # every sampled point of the sawtooth: above the seabed of every cell its track touches, with clearance
    t = mission.trajectory
    fx = (t.x_m - grid.x[0]) / grid.cell_size_m + 0.5
    fy = (t.y_m - grid.y[0]) / grid.cell_size_m + 0.5
    under = np.full(t.x_m.shape, np.inf)
    for ox in (-1e-9, 1e-9):
        for oy in (-1e-9, 1e-9):
            cx = np.clip(np.floor(fx + ox).astype(int), 0, grid.cols - 1)
            cy = np.clip(np.floor(fy + oy).astype(int), 0, grid.rows - 1)
            under = np.minimum(under, grid.depth[cy, cx])
    assert np.all(t.z_m <= under - glide.bottom_clearance_m + 1e-9)
    assert mission.waypoints.eta_s[-1] == pytest.approx(mission.travel_time_s, rel=1e-12)
    # flown in the continuous field the mission takes about what the planner's cell model said
    assert mission.travel_time_s == pytest.approx(path.travel_time_s, rel=0.05)
