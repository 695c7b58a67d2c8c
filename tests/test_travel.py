"""Travel planning: the paper's dive-depth numbers, safety over the seabed, commands and ETAs."""

from __future__ import annotations

import json
import math

import numpy as np
import oracle
import pytest
from conftest import make_grid, random_field, run_cli, write_grid_nc
from jsonschema import Draft202012Validator

from glidermission.errors import PlanningError
from glidermission.plan import PlannerSpec, plan_path
from glidermission.plan.cellpath import inflection_indices, timed
from glidermission.travel import GlideSettings, plan_mission

SCHEMA = json.loads((__import__("pathlib").Path(__file__).parents[1] / "schemas" / "plan.schema.json").read_text())


def deep_still(ny, nx, depth=5000.0):
    return np.zeros((ny, nx)), np.zeros((ny, nx)), np.full((ny, nx), depth)


@pytest.mark.parametrize(("goal", "cycles", "dive"), [
    ("1,1", 1, 200.0),                  # a one-cell leg of 1000 m
    ("3,4", 1, 848.5281374238571),      # a diagonal leg of three cells, 4242.64 m
    ("12,1", 3, 800.0),                 # a straight 12 km leg in deep water
])
def test_paper_dive_depths_through_the_cli(tmp_path, goal, cycles, dive):
    grid = write_grid_nc(tmp_path / "deep.nc", *deep_still(6, 14))
    start = "0,1"
    result = run_cli("plan", "--grid", grid, "--start-cell", start, "--goal-cell", goal, "--speed", "0.3",
                     "--out", tmp_path / "o", "--formats", "json")
    assert result.returncode == 0, result.stderr
    doc = json.loads((tmp_path / "o" / "plan.json").read_text())
    Draft202012Validator(SCHEMA).validate(doc)
    dives = [w["dive_depth_m"] for w in doc["waypoints"]]
    assert len(dives) == cycles + 1 and dives[-1] == 0.0
    assert dives[:-1] == pytest.approx([dive] * cycles, abs=1e-4)
    assert doc["summary"]["max_dive_depth_m"] == pytest.approx(dive, abs=1e-4)
    assert doc["waypoints"][0]["kind"] == "start" and doc["waypoints"][-1]["kind"] == "goal"
    assert max(doc["trajectory"]["z_m"]) == pytest.approx(dive, abs=1e-3)


def test_only_the_cycles_over_a_shallow_bank_dive_no_deeper_than_the_bank():
    u, v, depth = deep_still(5, 30)
    depth[2, 10] = 150.0  # the bank, on the first leg
    cells = np.array([[x, 2] for x in range(0, 21)] + [[20 + k, 2 + k] for k in range(1, 3)])
    grid = make_grid(u, v, depth)
    path = timed(grid, "astar", cells, 0.3, 0.0, 0)
    mission = plan_mission(grid, path, GlideSettings(speed_mps=0.3, bottom_clearance_m=10.0))
    w = mission.waypoints
    # a cycle that runs along a step touching the bank's cell (x from 9 to 11) dives no deeper than 140 m
    x = (w.x_m - grid.x[0]) / 1000.0
    near = (x[1:] > 9.0) & (x[:-1] < 11.0)
    assert near.any() and np.all(w.dive_depth_m[:-1][near] <= 140.0 + 1e-6)
    assert w.dive_depth_m[:-1][~near].max() > 140.0  # deep water away from it gets deeper dives
    assert w.kind[0] == "start" and w.kind[-1] == "goal"
    # the diagonal second leg (2.83 km) fits one cycle of 566 m at h/f = 0.2 in still water
    second = w.leg[:-1] == 1
    assert w.dive_depth_m[:-1][second] == pytest.approx([0.2 * 2 * math.sqrt(2) * 1000], rel=1e-6)


def test_a_shoal_on_the_straight_line_is_routed_around(tmp_path):
    u, v, depth = deep_still(3, 12)
    depth[1, 6] = 15.0  # shallower than 10 m clearance + 10 m dive: an obstacle, not a refusal
    grid = write_grid_nc(tmp_path / "shoal.nc", u, v, depth)
    out = tmp_path / "o"
    result = run_cli("plan", "--grid", grid, "--start-cell", "0,1", "--goal-cell", "11,1", "--speed", "0.3",
                     "--neighbours", "8", "--formats", "json", "--out", out)
    assert result.returncode == 0, result.stderr
    assert "1 water cell too shallow" in result.stdout
    doc = json.loads((out / "plan.json").read_text())
    assert doc["grid"]["too_shallow_cells"] == 1 and doc["grid"]["min_glidable_depth_m"] == 20.0
    assert [6, 1] not in doc["path_cells"]
    # the corner rule holds for shallows as for land: no diagonal cuts past the shoal's corners either
    cells = np.array(doc["path_cells"])
    for (x0, y0), (x1, y1) in zip(cells[:-1], cells[1:]):
        assert (6, 1) not in {(x0, y1), (x1, y0)}
    glidable = np.where(depth >= 20.0, depth, -1.0)
    assert doc["planner"]["graph_time_s"] == pytest.approx(oracle.solve(u, v, glidable, 0.3, 1000.0, (0, 1), (11, 1)),
                                                 rel=1e-9)


def cell_depth_under(grid, x, y):
    """Shallowest depth of every cell whose closed square contains (x, y): points on edges see both sides."""
    fx = (x - grid.x[0]) / grid.cell_size_m + 0.5
    fy = (y - grid.y[0]) / grid.cell_size_m + 0.5
    best = np.full(np.shape(x), np.inf)
    for ox in (-1e-9, 1e-9):
        for oy in (-1e-9, 1e-9):
            cx = np.clip(np.floor(fx + ox).astype(int), 0, grid.cols - 1)
            cy = np.clip(np.floor(fy + oy).astype(int), 0, grid.rows - 1)
            best = np.minimum(best, grid.depth[cy, cx])
    return best


@pytest.mark.parametrize("seed", range(6))
def test_no_sampled_point_of_any_v_lies_below_the_seabed(seed):
    rng = np.random.default_rng(100 + seed)
    u, v, _ = random_field(rng, 30, 40, 0.8, 0.3, 0.0)
    depth = rng.uniform(60.0, 1500.0, (30, 40))
    grid = make_grid(u, v, depth)
    path = plan_path(grid, (1, 1), (38, 28), 0.3, PlannerSpec("astar"))
    glide = GlideSettings(speed_mps=0.3, max_depth_m=600.0, bottom_clearance_m=25.0)
    mission = plan_mission(grid, path, glide)
    w = mission.waypoints
    assert len(inflection_indices(path.cells)) > 3
    assert w.dive_depth_m.max() <= glide.max_depth_m
    assert (w.x_m[0], w.y_m[0]) == grid.cell_xy((1, 1)) and (w.x_m[-1], w.y_m[-1]) == grid.cell_xy((38, 28))
    assert np.all(np.diff(w.eta_s) > 0)
    # fixed pitch through the water: a cycle of dive h lasts h / (γ·Vg)
    np.testing.assert_allclose(np.diff(w.eta_s), w.dive_depth_m[:-1] / (0.2 * 0.3), rtol=1e-9)
    # the sampled flown sawtooth stays above the seabed of every cell its points touch, with the clearance
    t = mission.trajectory
    assert np.all(t.z_m <= cell_depth_under(grid, t.x_m, t.y_m) - glide.bottom_clearance_m + 1e-9)
    # the surfacing waypoints lie on the planned route
    px, py = grid.x[path.cells[:, 0]], grid.y[path.cells[:, 1]]
    for x, y in zip(w.x_m, w.y_m):
        ax, ay, bx, by = px[:-1], py[:-1], px[1:], py[1:]
        s = np.clip(((x - ax) * (bx - ax) + (y - ay) * (by - ay)) / ((bx - ax) ** 2 + (by - ay) ** 2), 0, 1)
        assert np.hypot(ax + s * (bx - ax) - x, ay + s * (by - ay) - y).min() < 1e-6


def test_heading_commands_hold_the_track_in_a_uniform_current():
    u, v, depth = deep_still(20, 30)
    u[:] = 0.12
    v[:] = -0.07
    grid = make_grid(u, v, depth)
    path = plan_path(grid, (2, 17), (27, 3), 0.3, PlannerSpec("astar"))
    mission = plan_mission(grid, path, GlideSettings(speed_mps=0.3))
    w = mission.waypoints
    assert len(w) > 3
    for k in range(len(w) - 1):
        h = math.radians(w.heading_deg[k])
        dt = w.eta_s[k + 1] - w.eta_s[k]
        x = w.x_m[k] + (0.3 * math.sin(h) + 0.12) * dt
        y = w.y_m[k] + (0.3 * math.cos(h) - 0.07) * dt
        assert math.hypot(x - w.x_m[k + 1], y - w.y_m[k + 1]) < 1e-6 * max(1.0, dt)


def test_kinds_mark_turns():
    u, v, depth = deep_still(10, 10)
    cells = np.array([[0, 0], [1, 0], [2, 0], [3, 1], [4, 2], [4, 3]])
    grid = make_grid(u, v, depth)
    mission = plan_mission(grid, timed(grid, "astar", cells, 0.3, 0.0, 0), GlideSettings(speed_mps=0.3))
    assert mission.waypoints.kind == ("start", "turn", "turn", "goal")
    assert list(inflection_indices(cells)) == [0, 2, 4, 5]


def test_infeasible_path_has_no_mission():
    u, v, depth = deep_still(3, 11)
    u[0, 5] = -0.5
    grid = make_grid(u, v, depth)
    path = plan_path(grid, (0, 0), (10, 0), 0.3, PlannerSpec("astar-distance"))
    with pytest.raises(PlanningError):
        plan_mission(grid, path, GlideSettings(speed_mps=0.3))


def test_plan_geojson_opens_as_geojson(tmp_path):
    result = run_cli("plan", "--out", tmp_path / "o", "--formats", "json,geojson", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    from pyproj import Geod, Transformer

    gj = json.loads((tmp_path / "o" / "plan.geojson").read_text())
    plan = json.loads((tmp_path / "o" / "plan.json").read_text())
    assert gj["type"] == "FeatureCollection"
    route, *points = gj["features"]
    assert route["geometry"]["type"] == "LineString" and len(points) == len(plan["waypoints"])
    assert {"dive_depth_m", "heading_deg", "eta_s", "kind"} <= set(points[1]["properties"])
    # RFC 7946 order (lon, lat): back in the plan's metric frame every point lies on the route (refined by default)
    lonlat = np.array(route["geometry"]["coordinates"])
    assert np.all(np.abs(lonlat[:, 1]) <= 90) and lonlat[:, 0].mean() > 100  # east of Taiwan, not swapped
    x, y = Transformer.from_crs("EPSG:4326", plan["grid"]["crs"], always_xy=True).transform(lonlat[:, 0], lonlat[:, 1])
    g = plan["grid"]
    cells = np.array(plan["path_cells"], dtype=float)
    cx, cy = g["x0_m"] + cells[:, 0] * g["cell_size_m"], g["y0_m"] + cells[:, 1] * g["cell_size_m"]
    if plan["route_line"] is not None:
        cx, cy = np.array(plan["route_line"]["x_m"]), np.array(plan["route_line"]["y_m"])
        assert cx[0] == pytest.approx(g["x0_m"] + cells[0, 0] * g["cell_size_m"])  # from the start cell's centre
    for px, py in zip(x, y):
        ax, ay, bx, by = cx[:-1], cy[:-1], cx[1:], cy[1:]
        t = np.clip(((px - ax) * (bx - ax) + (py - ay) * (by - ay)) / ((bx - ax) ** 2 + (by - ay) ** 2), 0, 1)
        assert np.hypot(ax + t * (bx - ax) - px, ay + t * (by - ay) - py).min() < 1e-3
    length = Geod(ellps="WGS84").line_length(lonlat[:, 0], lonlat[:, 1])
    assert length == pytest.approx(plan["distance_m"], rel=5e-3)  # the projection keeps distances near its centre
    assert "glide cycles" in result.stdout and "dive depth" in result.stdout
