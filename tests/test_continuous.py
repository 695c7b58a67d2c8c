"""The default plan against the continuous optimum: the exact straight line in uniform currents, the level-set front
on a meandering jet and a double gyre; the level-set planner against the exact answer at two resolutions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import make_grid, random_field

from glidermission.errors import Infeasible
from glidermission.plan import PlannerSpec, plan_path
from glidermission.plan.spec import DEFAULT_PLANNER
from glidermission.travel import GlideSettings, plan_mission

VG = 0.3
DEEP = 4000.0
N = 61  # cells a side, 1 km each


def exact(c: tuple[float, float], d: np.ndarray) -> float | None:
    """T = D / (c·ê + √(Vg² − (c×ê)²)): the straight line, the optimum in a uniform current (None: unreachable)."""
    distance = float(np.hypot(*d))
    ex, ey = d / distance
    along, cross = c[0] * ex + c[1] * ey, c[0] * ey - c[1] * ex
    if VG * VG - cross * cross < 0 or along + math.sqrt(VG * VG - cross * cross) <= 0:
        return None
    return distance / (along + math.sqrt(VG * VG - cross * cross))


def uniform(ratio: float, toward_deg: float, n: int = N, cell: float = 1000.0):
    c = (ratio * VG * math.cos(math.radians(toward_deg)), ratio * VG * math.sin(math.radians(toward_deg)))
    return make_grid(np.full((n, n), c[0]), np.full((n, n), c[1]), np.full((n, n), DEEP), cell=cell), c


@pytest.mark.parametrize("ratio,toward", [(0.0, 0.0), (0.5, 10.0), (1.2, 30.0), (1.5, 30.0)])
def test_the_default_plan_flies_the_straight_line_optimum_in_every_direction(ratio, toward):
    grid, c = uniform(ratio, toward)
    glide = GlideSettings(speed_mps=VG)
    start = (N // 2, N // 2)
    bearings = list(np.arange(7.0, 360.0, 30.0))  # off the grid's axes and diagonals
    if ratio > 1:  # a current stronger than the vehicle leaves a cone of ground directions: across all of it
        half = math.degrees(math.asin(1 / ratio))
        bearings += list(toward + np.linspace(-0.97 * half, 0.97 * half, 7))
    checked = 0
    for bearing in bearings:
        goal = (int(round(start[0] + 26 * math.cos(math.radians(bearing)))),
                int(round(start[1] + 26 * math.sin(math.radians(bearing)))))
        best = exact(c, np.subtract(goal, start) * 1000.0)
        if best is None:  # the water does not allow it: neither may the plan
            with pytest.raises(Infeasible):
                plan_path(grid, start, goal, VG, DEFAULT_PLANNER)
            continue
        mission = plan_mission(grid, plan_path(grid, start, goal, VG, DEFAULT_PLANNER), glide)
        assert mission.travel_time_s <= best * 1.003, (bearing, mission.travel_time_s / best)
        assert mission.travel_time_s >= best * (1 - 1e-6), (bearing, mission.travel_time_s / best)
        checked += 1
    assert checked >= 7


def test_a_goal_between_the_graphs_headings_is_reached():
    """A 1.2·Vg current leaves a narrow cone of ground directions; one the 32 moves miss is still planned."""
    grid, c = uniform(1.2, 30.0, n=80)
    start, goal = (40, 40), (43, 75)  # 4.9° inside the edge of the cone
    with pytest.raises(Infeasible):
        plan_path(grid, start, goal, VG, PlannerSpec(neighbours=32))
    mission = plan_mission(grid, plan_path(grid, start, goal, VG, DEFAULT_PLANNER), GlideSettings(speed_mps=VG))
    best = exact(c, np.subtract(goal, start) * 1000.0)
    assert best * (1 - 1e-6) <= mission.travel_time_s <= best * 1.003


def test_refine_off_is_the_graph_route_and_refined_is_never_slower():
    rng = np.random.default_rng(5)
    u, v, depth = random_field(rng, 40, 40, 0.8, VG, islands=0.08)
    depth[:3, :3] = depth[-3:, -3:] = 3000.0
    grid = make_grid(u, v, depth)
    graph = plan_path(grid, (1, 1), (38, 38), VG, PlannerSpec(neighbours=32))
    assert graph.line is None and graph.travel_time_s == graph.graph_time_s
    refined = plan_path(grid, (1, 1), (38, 38), VG, DEFAULT_PLANNER)
    assert refined.graph_time_s == graph.graph_time_s
    assert refined.travel_time_s <= graph.travel_time_s
    line = refined.line
    assert line is not None and line.x_m[0] == grid.x[1] and line.y_m[-1] == grid.y[38]
    for k in range(len(line.x_m) - 1):  # land is a wall: sampled finely, every point of the line is in glidable water
        s = np.linspace(0.0, 1.0, 400)
        fx = (line.x_m[k] + s * (line.x_m[k + 1] - line.x_m[k])) / 1000.0
        fy = (line.y_m[k] + s * (line.y_m[k + 1] - line.y_m[k])) / 1000.0
        assert grid.glidable[np.floor(fy + 0.5).astype(int), np.floor(fx + 0.5).astype(int)].all(), k
    glide = GlideSettings(speed_mps=VG)
    assert plan_mission(grid, refined, glide).travel_time_s <= plan_mission(grid, graph, glide).travel_time_s * 1.001


def test_the_levelset_planner_is_exact_in_a_uniform_current_at_two_resolutions():
    front = []
    for n, cell in ((41, 1500.0), (81, 750.0)):
        grid, c = uniform(0.5, 10.0, n=n, cell=cell)
        start, goal = (n // 8, n // 8), (n - 1 - n // 8, n // 2)
        best = exact(c, np.subtract(goal, start) * cell)
        path = plan_path(grid, start, goal, VG, PlannerSpec(algorithm="levelset", refine=False))
        assert path.algorithm == "levelset"
        assert abs(path.travel_time_s / best - 1) < 0.002, (n, path.travel_time_s / best)
        front.append(abs(path.graph_time_s / best - 1))  # the front itself
    assert front[1] < 0.6 * front[0] and front[1] < 0.002, front  # converging under refinement (first order)


def jet(n: int, cell: float):
    """A meandering jet eastward across the middle, divergence-free (ψ = −U·L·tanh(η)), max |c| = 1.5·Vg."""
    yy, xx = np.mgrid[0:n, 0:n] * (cell / 1000.0)
    width, amp, k = 8.0, 6.0, 2 * math.pi / 40.0
    eta = (yy - 30.0 - amp * np.sin(k * xx)) / width
    u = 1.0 / np.cosh(eta) ** 2
    v = amp * k * np.cos(k * xx) / np.cosh(eta) ** 2
    scale = 1.5 * VG / np.hypot(u, v).max()
    return make_grid(u * scale, v * scale, np.full((n, n), DEEP), cell=cell)


def gyre(n: int, cell: float):
    """The static double gyre (ψ = sin(πx)·sin(πy) on [0, 2] × [0, 1], stretched to the grid), max |c| = 1.5·Vg."""
    yy, xx = np.mgrid[0:n, 0:n] * (cell / 1000.0)
    x, y = 2.0 * xx / 60.0, yy / 60.0
    u = -np.pi * np.sin(np.pi * x) * np.cos(np.pi * y)
    v = np.pi * np.cos(np.pi * x) * np.sin(np.pi * y)
    scale = 1.5 * VG / np.hypot(u, v).max()
    return make_grid(u * scale, v * scale, np.full((n, n), DEEP), cell=cell)


@pytest.mark.parametrize("field,start,goal", [(jet, (30, 4), (34, 56)), (gyre, (8, 8), (52, 50))])
def test_the_default_plan_is_within_0_3_percent_of_the_level_set(field, start, goal):
    fine = [plan_path(field(2 * 60 + 1, 500.0), (2 * start[0], 2 * start[1]), (2 * goal[0], 2 * goal[1]), VG,
                      PlannerSpec(algorithm="levelset", refine=False)).travel_time_s]
    grid = field(61, 1000.0)
    level = plan_path(grid, start, goal, VG, PlannerSpec(algorithm="levelset", refine=False)).travel_time_s
    assert abs(level / fine[0] - 1) < 0.003  # converging: the front at half the cell size agrees
    path = plan_path(grid, start, goal, VG, DEFAULT_PLANNER)
    mission = plan_mission(grid, path, GlideSettings(speed_mps=VG))
    assert path.travel_time_s <= level * 1.003
    assert mission.travel_time_s <= level * 1.003, mission.travel_time_s / level
    assert np.median(mission.waypoints.open_loop_miss_m[:-1]) < 50.0  # the refined plan still flies open loop


def test_the_levelset_front_follows_currents_that_change_in_time():
    """A uniform current turning from 0.8·Vg eastward to 0.8·Vg northward over 20 h: whatever the route, the water
    carries the vehicle by C(t) = ∫c dt, so the earliest arrival T solves |d − C(T)| = Vg·T."""
    from dataclasses import replace as with_

    from glidermission.ocean.series import CurrentSeries, pack

    n, cell, turn = 61, 1000.0, 20 * 3600.0
    shape = (n, n)
    east, north = np.zeros((2, *shape)), np.zeros((2, *shape))
    east[0], north[1] = 0.8 * VG, 0.8 * VG
    grid = make_grid(east[0], north[0], np.full(shape, DEEP))
    grid = with_(grid, series=CurrentSeries(t0="2020-01-01T00:00:00Z", times_s=np.array([0.0, turn]),
                                            u=pack(east, "u"), v=pack(north, "v")))
    start, goal = (5, 30), (52, 40)
    d = np.subtract(goal, start) * cell

    def drift(t: float) -> np.ndarray:  # ∫c dt of the packed currents, linear between the snapshots, then held
        ce, cn = np.round(0.8 * VG / 2e-4) * 2e-4, np.round(0.8 * VG / 2e-4) * 2e-4
        s = min(t, turn)
        carried = np.array([ce * (s - s * s / (2 * turn)), cn * s * s / (2 * turn)])
        return carried + (np.array([0.0, cn]) * (t - turn) if t > turn else 0.0)

    lo, hi = 0.0, 1e6
    for _ in range(200):  # |d − C(T)| − Vg·T falls through zero once
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if np.hypot(*(d - drift(mid))) > VG * mid else (lo, mid)
    path = plan_path(grid, start, goal, VG, PlannerSpec(algorithm="levelset", refine=False))
    assert abs(path.graph_time_s / lo - 1) < 0.005, path.graph_time_s / lo  # the front
    assert abs(path.travel_time_s / lo - 1) < 0.003, path.travel_time_s / lo  # its route, flown
