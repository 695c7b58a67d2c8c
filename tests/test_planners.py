"""Planners against an independent Dijkstra, analytic cases and the paper's claims."""

from __future__ import annotations

import math

import numpy as np
import oracle
import pytest
from conftest import make_grid, random_field

from glidermission.errors import PlanningError
from glidermission.plan import PlannerSpec, plan_path
from glidermission.plan.velocity import ground_speed

SPEED = 0.4


def random_endpoints(rng, depth):
    water = np.argwhere(depth > 0)
    a, b = rng.choice(len(water), 2, replace=False)
    return tuple(int(c) for c in water[a][::-1]), tuple(int(c) for c in water[b][::-1])


CASES = [(seed, ratio, islands, smooth)
         for seed, (ratio, islands, smooth) in enumerate(
             [(r, i, s) for r in (2.5, 1.5, 0.5, 4.0) for i in (0.0, 0.08, 0.25) for s in (True, False)])]


@pytest.mark.parametrize(("seed", "ratio", "islands", "smooth"), CASES)
def test_optimal_time_matches_dijkstra(seed, ratio, islands, smooth):
    rng = np.random.default_rng(seed)
    ny, nx = rng.integers(8, 40, 2)
    u, v, depth = random_field(rng, ny, nx, ratio, SPEED, islands, smooth)
    start, goal = random_endpoints(rng, depth)
    grid = make_grid(u, v, depth)
    u, v = grid.u, grid.v  # the currents as the map keeps them (float32)
    best = oracle.solve(u, v, depth, SPEED, 1000.0, start, goal)
    for spec in (PlannerSpec("astar"), PlannerSpec("neural"), PlannerSpec("neural", neural_schedule="paper")):
        if not np.isfinite(best):
            with pytest.raises(PlanningError):
                plan_path(grid, start, goal, SPEED, spec)
            continue
        path = plan_path(grid, start, goal, SPEED, spec)
        assert path.graph_time_s == pytest.approx(best, rel=1e-9)
        if spec.neural_schedule == "paper":  # one move per iteration: at least the optimal path's moves, plus one
            assert path.iterations >= len(path.cells)
        assert oracle.path_cost(u, v, depth, SPEED, 1000.0, path.cells) == pytest.approx(best, rel=1e-9)
        assert tuple(path.cells[0]) == start and tuple(path.cells[-1]) == goal


def jet(ny, nx, ratio):
    """An analytic jet with eddies, in float64 (its values are not float32's)."""
    yy, xx = np.mgrid[0:ny, 0:nx].astype(float)
    u = ratio * SPEED * np.exp(-(((yy - ny / 2) / 5.0) ** 2)) + 0.3 * SPEED * np.cos(xx / 7.0 + 0.4)
    v = 0.4 * SPEED * np.sin(xx / 9.0 + 1.1) * np.cos(yy / 11.0)
    return u, v, np.full((ny, nx), 1000.0)


def oracle_edges(u, v, depth, neighbours):
    if neighbours == 8:
        return oracle.edges(u, v, depth, SPEED, 1000.0)
    return oracle.piecewise_edges(u, v, depth, SPEED, 1000.0, neighbours)


@pytest.mark.parametrize(("ratio", "neighbours"), [(1.5, 8), (2.5, 16), (2.5, 32), (0.5, 32)])
def test_float32_currents_plan_the_float64_optimum(ratio, neighbours):
    """A map keeps its currents in float32 (half the memory of float64; products ship no finer) and plans in float64.
    Against the float64 oracle on the field as given: every move's time through the kept currents is within δ of
    its time through the given ones (δ found from the oracle's edges on both), so the optimum is within δ of the
    float64 optimum and the route found is optimal in float64 to 2δ. δ reaches 1e-5 on the moves a strong current
    almost stops, but the optima agree to 1e-9."""
    u, v, depth = jet(30, 40, ratio)
    grid = make_grid(u, v, depth)
    assert grid.u.dtype == np.float32 and not np.array_equal(grid.u, u)
    s64, t64, w64 = oracle_edges(u, v, depth, neighbours)
    s32, t32, w32 = oracle_edges(grid.u, grid.v, depth, neighbours)
    assert np.array_equal(s64, s32) and np.array_equal(t64, t32)  # no move is made or lost by the rounding
    delta = float(np.max(np.abs(w32 / w64 - 1.0)))
    assert 0.0 < delta < 1e-4  # the most, 1e-5, on moves the current almost stops
    start, goal = (1, 2), (38, 27)
    best = oracle.solve_n(u, v, depth, SPEED, 1000.0, start, goal, neighbours)
    assert np.isfinite(best)
    for algorithm in ("astar", "neural"):
        path = plan_path(grid, start, goal, SPEED, PlannerSpec(algorithm, neighbours=neighbours))
        assert abs(path.graph_time_s - best) <= min(delta, 1e-8) * best  # measured: 1e-9 at most
        flown = oracle.path_cost_n(u, v, depth, SPEED, 1000.0, path.cells, neighbours)
        assert best * (1 - 1e-12) <= flown <= best * (1 + min(2 * delta, 1e-8))


def test_some_random_cases_are_reachable_and_some_not():
    """Guard the parametrised test against silently testing only one branch."""
    reachable = 0
    for seed, ratio, islands, smooth in CASES:
        rng = np.random.default_rng(seed)
        ny, nx = rng.integers(8, 40, 2)
        u, v, depth = random_field(rng, ny, nx, ratio, SPEED, islands, smooth)
        start, goal = random_endpoints(rng, depth)
        reachable += np.isfinite(oracle.solve(u, v, depth, SPEED, 1000.0, start, goal))
    assert 0.5 * len(CASES) < reachable < len(CASES)


def still(ny, nx, depth=100.0):
    return np.zeros((ny, nx)), np.zeros((ny, nx)), np.full((ny, nx), depth)


@pytest.mark.parametrize("algorithm", ["astar", "neural", "astar-distance"])
def test_still_water_straight_and_diagonal(algorithm):
    grid = make_grid(*still(6, 10))
    straight = plan_path(grid, (0, 2), (9, 2), 0.5, PlannerSpec(algorithm))
    assert straight.graph_time_s == pytest.approx(9 * 1000.0 / 0.5, rel=1e-12)
    assert straight.distance_m == pytest.approx(9000.0)
    diagonal = plan_path(grid, (0, 0), (5, 5), 0.5, PlannerSpec(algorithm))
    assert diagonal.graph_time_s == pytest.approx(5 * np.sqrt(2) * 1000.0 / 0.5, rel=1e-12)
    assert len(diagonal.cells) == 6


@pytest.mark.parametrize("algorithm", ["astar", "neural"])
def test_uniform_current_along_the_move_adds_to_speed(algorithm):
    u, v, depth = still(3, 12)
    u[:] = 0.25
    path = plan_path(make_grid(u, v, depth), (0, 1), (11, 1), 0.3, PlannerSpec(algorithm))
    assert path.graph_time_s == pytest.approx(11 * 1000.0 / 0.55, rel=1e-12)


def test_cross_current_stronger_than_vehicle_makes_move_infeasible():
    assert ground_speed(0.0, 0.5, 1.0, 0.0, 0.3) < 0
    assert ground_speed(0.0, 0.2, 1.0, 0.0, 0.3) == pytest.approx(np.sqrt(0.3**2 - 0.2**2))
    u, v, depth = still(1, 6)
    v[:] = 0.5  # northward everywhere, the corridor runs east and has no room to drift
    with pytest.raises(PlanningError, match="currents"):
        plan_path(make_grid(u, v, depth), (0, 0), (5, 0), 0.3, PlannerSpec("astar"))


def test_ground_speed_against_a_cross_current_is_the_velocity_triangle():
    speed = ground_speed(0.0, 0.2, 1.0, 0.0, 0.3)  # current north, want east
    assert speed == pytest.approx(math.sqrt(0.3**2 - 0.2**2), rel=1e-12)  # steer south of east to cancel it


@pytest.mark.parametrize("algorithm", ["astar", "neural"])
def test_direct_line_blocked_by_current_forces_a_detour(algorithm):
    u, v, depth = still(11, 21)
    v[5, 4:17] = -0.5  # a narrow southward jet across the direct line, stronger than the vehicle
    grid = make_grid(u, v, depth)
    path = plan_path(grid, (0, 5), (20, 5), 0.3, PlannerSpec(algorithm))
    best = oracle.solve(grid.u, grid.v, depth, 0.3, 1000.0, (0, 5), (20, 5))
    assert path.graph_time_s == pytest.approx(best, rel=1e-9)
    assert path.travel_time_s > 20 * 1000 / 0.3
    assert any(y != 5 for _, y in path.cells)


def test_neural_finds_the_optimum_on_a_month_long_corridor():
    rng = np.random.default_rng(7)
    u, v, depth = still(4, 450)
    u[:] = rng.uniform(-0.03, 0.03, u.shape)
    v[:] = rng.uniform(-0.03, 0.03, u.shape)
    depth[1, 5:440] = -1.0  # a long island splitting the corridor
    grid = make_grid(u, v, depth)
    best = oracle.solve(grid.u, grid.v, depth, 0.15, 1000.0, (0, 1), (449, 2))
    assert best > 30 * 86400
    assert np.exp(-0.0005 * best) == 0.0  # the literal activity would underflow to nothing
    path = plan_path(grid, (0, 1), (449, 2), 0.15, PlannerSpec("neural"))
    assert path.graph_time_s == pytest.approx(best, rel=1e-9)


def test_neural_beta_below_one_is_a_per_hop_penalty():
    """The log form's claim: β < 1 adds −ln(β)/γ per move; checked on the oracle with that penalty."""
    rng = np.random.default_rng(3)
    u, v, depth = random_field(rng, 20, 30, 1.5, SPEED, 0.1)
    grid = make_grid(u, v, depth)
    u, v = grid.u, grid.v
    start, goal = random_endpoints(rng, depth)
    kappa = -np.log(0.5) / 0.0005  # written from the paper's g with β = 0.5 and γ = 0.0005
    best = oracle.solve(u, v, depth, SPEED, 1000.0, start, goal, hop_penalty=kappa)
    if not np.isfinite(best):
        pytest.skip("endpoints unreachable for this seed")
    spec = PlannerSpec("neural", neural_gamma=0.0005, neural_beta=0.5)
    path = plan_path(grid, start, goal, SPEED, spec)
    cost = oracle.path_cost(u, v, depth, SPEED, 1000.0, path.cells) + kappa * (len(path.cells) - 1)
    assert cost == pytest.approx(best, rel=1e-9)


def test_distance_astar_finds_shortest_path_ignoring_currents():
    rng = np.random.default_rng(11)
    for _ in range(10):
        u, v, depth = random_field(rng, 25, 35, 2.5, SPEED, 0.2)
        start, goal = random_endpoints(rng, depth)
        shortest = oracle.solve(u, v, depth, SPEED, 1000.0, start, goal, cost="distance")
        if not np.isfinite(shortest):
            continue
        path = plan_path(make_grid(u, v, depth), start, goal, SPEED, PlannerSpec("astar-distance"))
        assert path.distance_m == pytest.approx(shortest, rel=1e-12)


def test_distance_astar_reports_a_step_against_the_current_infeasible():
    u, v, depth = still(3, 11)
    u[0, 5] = -0.5  # one cell of strong westward current on the straight line
    grid = make_grid(u, v, depth)
    traditional = plan_path(grid, (0, 0), (10, 0), 0.3, PlannerSpec("astar-distance"))
    assert not traditional.feasible and traditional.travel_time_s is None
    assert traditional.infeasible_step == 5
    improved = plan_path(grid, (0, 0), (10, 0), 0.3, PlannerSpec("astar"))
    assert improved.feasible and all(tuple(c) != (5, 0) for c in improved.cells)


def test_improved_astar_beats_traditional_on_a_strong_current_map():
    """A Table-1-style comparison: the time-cost A* is never slower and here strictly faster."""
    rng = np.random.default_rng(5)
    strictly_faster = compared = 0
    while compared < 8:
        u, v, depth = random_field(rng, 17, 26, 2.5, 0.4107, 0.05)
        start, goal = random_endpoints(rng, depth)
        grid = make_grid(u, v, depth)
        try:
            improved = plan_path(grid, start, goal, 0.4107, PlannerSpec("astar"))
        except PlanningError:
            continue
        compared += 1
        traditional = plan_path(grid, start, goal, 0.4107, PlannerSpec("astar-distance"))
        if traditional.feasible:
            assert improved.travel_time_s <= traditional.travel_time_s * (1 + 1e-12)
            strictly_faster += improved.travel_time_s < 0.99 * traditional.travel_time_s
        else:
            strictly_faster += 1
    assert strictly_faster >= 5


def test_start_equals_goal_is_a_zero_length_plan():
    grid = make_grid(*still(3, 3))
    for algorithm in ("astar", "neural", "astar-distance"):
        path = plan_path(grid, (1, 1), (1, 1), 0.3, PlannerSpec(algorithm))
        assert path.travel_time_s == 0.0 and len(path.cells) == 1


def test_no_corner_cutting_past_land():
    u, v, depth = still(2, 2)
    depth[0, 1] = depth[1, 0] = -5.0
    with pytest.raises(PlanningError, match="land"):
        plan_path(make_grid(u, v, depth), (0, 0), (1, 1), 0.3, PlannerSpec("astar"))


@pytest.mark.parametrize("neighbours", [8, 16, 32])
def test_the_heuristic_is_the_linear_programmes_bound(neighbours):
    """h(D) = min Σ n_k c_k subject to Σ n_k d_k = D, n ≥ 0 (heuristic.py), solved here by scipy's linprog."""
    from scipy.optimize import linprog

    from glidermission.plan.heuristic import vertices
    from glidermission.plan.moves import neighbourhood

    rng = np.random.default_rng(neighbours)
    moves = neighbourhood(neighbours)
    d = np.stack([moves.dx, moves.dy]).astype(float)
    for _ in range(5):
        costs = moves.length * rng.uniform(500.0, 9000.0, moves.count)  # s a move: a jet favours some directions
        hx, hy = vertices(moves, costs)
        for target in rng.integers(-40, 41, size=(6, 2)):
            bound = linprog(costs, A_eq=d, b_eq=target, bounds=(0, None)).fun
            h = max(0.0, float(np.max(hx * target[0] + hy * target[1])))
            assert h <= bound * (1 + 1e-9) + 1e-9  # admissible
            assert h == pytest.approx(bound, rel=1e-7, abs=1e-6)  # and as tight as the bound


def test_a_neural_table_larger_than_the_memory_free_is_refused_before_it_is_made():
    """A sea of broadcast arrays (no memory of its own) whose 32-move table would not fit: one line, no attempt."""
    from glidermission.errors import OptionError
    from glidermission.ocean.memory import available_bytes

    have = available_bytes()
    if have is None:
        pytest.skip("the free memory cannot be read here")
    side = int(math.sqrt(have / (8 * 32))) + 64
    if side > 20_000:
        pytest.skip("more memory free than a test grid can outgrow")
    grid = make_grid(np.broadcast_to(0.1, (side, side)), np.broadcast_to(0.0, (side, side)),
                     np.broadcast_to(500.0, (side, side)))
    with pytest.raises(OptionError, match=r"table of 32 move times a cell needs .* --algorithm astar"):
        plan_path(grid, (1, 1), (side - 2, side - 2), 0.3, PlannerSpec("neural", neighbours=32))


def test_the_search_heap_pops_in_the_order_python_s_heapq_does():
    """Pushes and pops interleaved, with many ties: every pop gives the least key, as the standard library's heapq
    does, and what is left is what heapq holds."""
    import heapq

    from glidermission.plan.heap import heap_pop, heap_push

    rng = np.random.default_rng(21)
    keys, items = np.empty(4096), np.empty(4096, dtype=np.int64)
    size, reference, popped, want = 0, [], [], []
    for step in range(20000):
        if size and rng.random() < 0.45:
            popped.append(keys[0])
            size = heap_pop(keys, items, size)
            want.append(heapq.heappop(reference)[0])
        elif size < 4096:
            key = float(rng.integers(0, 300))  # many ties
            size = heap_push(keys, items, size, key, step)
            heapq.heappush(reference, (key, step))
    assert popped == want and size == len(reference)
    assert sorted(keys[:size]) == sorted(k for k, _ in reference)
