"""Coarse-to-fine: within 0.5 % of the full-resolution optimum (scipy's Dijkstra on the written model, and the
label-setting search where the currents change in time), never faster than it, through a one-cell strait, and as
the command line and plan.json say."""

from __future__ import annotations

import json

import numpy as np
import oracle
import pytest
from conftest import make_grid, run_cli, write_grid_nc
from forecasts import earliest_arrival, series_grid

from glidermission.ocean.synthetic import synthetic_grid
from glidermission.plan import PlannerSpec, plan_path

SPEED = 0.3


@pytest.mark.parametrize(("seed", "islands", "neighbours"),
                         [(0, "many", 8), (1, "many", 32), (2, "none", 8), (3, "none", 32), (5, "many", 16)])
def test_within_half_a_percent_of_the_full_resolution_optimum(seed, islands, neighbours):
    n = 320  # 80 × 80 blocks: coarse-to-fine is for grids far larger, where a block is smaller than an island
    start, goal = (8, 8), (n - 9, n - 9)
    grid = synthetic_grid(n, n, seed=seed, islands=islands, ratio=2.5, speed=SPEED, keep=[start, goal])
    best = oracle.solve_n(grid.u, grid.v, grid.depth, SPEED, grid.cell_size_m, start, goal, neighbours)
    if not np.isfinite(best):
        pytest.skip("the jet walls the goal off on this move set")
    path = plan_path(grid, start, goal, SPEED, PlannerSpec(neighbours=neighbours, coarse_to_fine="on"))
    assert path.corridor_cells is not None and path.corridor_cells < grid.glidable.sum()
    assert best * (1 - 1e-9) <= path.travel_time_s <= 1.005 * best
    assert oracle.path_cost_n(grid.u, grid.v, grid.depth, SPEED, grid.cell_size_m, path.cells, neighbours) == \
        pytest.approx(path.travel_time_s, rel=1e-9)  # a route of the full grid's own moves


def test_a_one_cell_strait_through_a_thick_wall_is_found():
    """A wall eight cells thick with a one-cell strait: the blocks along it are mostly land."""
    n = 64
    depth = np.full((n, n), 200.0)
    depth[:, 28:36] = -5.0
    depth[10, 28:36] = 200.0
    grid = make_grid(np.full((n, n), 0.05), np.zeros((n, n)), depth)
    start, goal = (4, 40), (60, 40)
    path = plan_path(grid, start, goal, SPEED, PlannerSpec(neighbours=8, coarse_to_fine="on"))
    best = oracle.solve(grid.u, grid.v, grid.depth, SPEED, grid.cell_size_m, start, goal)
    assert path.travel_time_s == pytest.approx(best, rel=1e-9)
    assert any(y == 10 and 28 <= x < 36 for x, y in path.cells)


def test_currents_that_change_in_time_within_half_a_percent():
    rng = np.random.default_rng(4)
    n = 40
    yy, xx = np.mgrid[0:n, 0:n]
    u = np.stack([0.35 * np.sin(yy / 6.0 + k) + rng.uniform(-0.02, 0.02, (n, n)) for k in range(3)])
    v = np.stack([0.25 * np.cos(xx / 7.0 - k) for k in range(3)])
    depth = np.full((n, n), 300.0)
    depth[15:25, 12:18] = -10.0
    times = [0.0, 40_000.0, 80_000.0]
    grid = series_grid(u, v, depth, times)
    start, goal = (2, 20), (37, 22)
    path = plan_path(grid, start, goal, SPEED, PlannerSpec(neighbours=8, coarse_to_fine="on"))
    best = earliest_arrival(grid.series.u * grid.series.scale, grid.series.v * grid.series.scale, depth,
                            np.asarray(times), start, goal, 0.0, 8, SPEED)
    assert path.corridor_cells is not None
    assert best * (1 - 1e-9) <= path.travel_time_s <= 1.005 * best


def test_the_command_line_says_and_records_it(tmp_path):
    n = 48
    rng = np.random.default_rng(0)
    grid = write_grid_nc(tmp_path / "g.nc", rng.uniform(-0.1, 0.1, (n, n)), rng.uniform(-0.1, 0.1, (n, n)),
                         np.full((n, n), 400.0))
    common = ["plan", "--grid", str(grid), "--start-cell", "2,3", "--goal-cell", "45,44", "--formats", "json"]
    on = run_cli(*common, "--coarse-to-fine", "on", "--out", str(tmp_path / "on"))
    assert on.returncode == 0, on.stderr
    assert "coarse to fine" in on.stdout
    doc = json.loads((tmp_path / "on" / "plan.json").read_text())
    assert doc["planner"]["spec"]["coarse_to_fine"] == "on" and 0 < doc["planner"]["corridor_cells"] < n * n
    auto = run_cli(*common, "--out", str(tmp_path / "auto"))  # 2 304 cells: far below the automatic size
    assert auto.returncode == 0, auto.stderr
    assert "corridor_cells" not in json.loads((tmp_path / "auto" / "plan.json").read_text())["planner"]
    for value, said in (("sometimes", "--coarse-to-fine must be auto, on or off"),
                        ("on --algorithm levelset", "--coarse-to-fine on works with astar and neural")):
        bad = run_cli(*common, "--coarse-to-fine", *value.split(), "--out", str(tmp_path / "bad"))
        assert bad.returncode == 2 and said in bad.stderr, bad.stderr
        assert "Traceback" not in bad.stderr and not (tmp_path / "bad").exists()
