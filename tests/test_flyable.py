"""Plans a glider can fly: every cycle's command, held open loop from its surfacing waypoint in the plan's own
currents, brings the vehicle up at the next one — checked with an RK4 written here from the model and with the
simulator; the flown V's clear the seabed; dives follow the seabed."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import make_grid, run_cli
from rk4 import fly

import glidermission
from glidermission.ocean import write_grid
from glidermission.ocean.synthetic import georeference, synthetic_grid
from glidermission.plan import PlannerSpec, plan_path
from glidermission.travel import GlideSettings, plan_mission

DATA = glidermission.__file__.replace("__init__.py", "missions")


def misses(grid, mission):
    """Each cycle flown from its planned waypoint with its command: the miss, % of the cycle's length."""
    w = mission.waypoints
    out = []
    for k in range(len(w) - 1):
        ex, ey = fly(grid, w.x_m[k], w.y_m[k], w.heading_deg[k], w.dive_depth_m[k], mission.glide)
        out.append(100 * math.hypot(ex - w.x_m[k + 1], ey - w.y_m[k + 1]) /
                   math.hypot(w.x_m[k + 1] - w.x_m[k], w.y_m[k + 1] - w.y_m[k]))
    return np.array(out)


def eddy_mission():
    grid = synthetic_grid(60, 80, seed=4, islands="few", ratio=0.8, speed=0.4, keep=[(2, 2), (77, 57)])
    path = plan_path(grid, (2, 2), (77, 57), 0.4, PlannerSpec("astar", neighbours=16))
    return grid, plan_mission(grid, path, GlideSettings(speed_mps=0.4))


def paper_mission():
    from glidermission.ocean.build import load_environment
    from glidermission.usecases.spec import load_mission

    spec = load_mission(f"{DATA}/paper/71x158.toml")
    grid = load_environment(spec.environment, spec.vehicle.speed_mps, spec.vehicle.min_water_m)
    assert spec.vehicle.glide_frame == "ground"  # the paper's rule, as its mission file says
    path = plan_path(grid, spec.route.start.cell, spec.route.goal.cell, spec.vehicle.speed_mps, spec.planner)
    return grid, plan_mission(grid, path, spec.vehicle)


def demo_mission():
    from glidermission.resources import demo_mission as demo
    from glidermission.usecases.planning import plan
    from glidermission.usecases.spec import load_mission

    package = plan(load_mission(demo()))
    return package.grid, package.mission


@pytest.mark.parametrize("case", ["eddies", "paper 71x158", "demo"])
def test_open_loop_cycles_surface_at_the_next_waypoint(case):
    grid, mission = {"eddies": eddy_mission, "paper 71x158": paper_mission, "demo": demo_mission}[case]()
    pct = misses(grid, mission)
    print(f"{case}: {len(pct)} cycles, open-loop miss median {np.median(pct):.3f} %, worst {pct.max():.3f} % "
          f"of the cycle's length")
    assert np.median(pct) <= 1.0 and pct.max() <= 3.0
    # the plan's own report of the same, from the simulator's integrator
    reported = 100 * mission.waypoints.open_loop_miss_m[:-1] / np.hypot(np.diff(mission.waypoints.x_m),
                                                                         np.diff(mission.waypoints.y_m))
    assert np.median(reported) <= 1.0 and reported.max() <= 3.0


def test_the_simulator_flies_each_cycle_onto_the_next_waypoint():
    from glidermission.ocean.flow import FlowField
    from glidermission.travel.glide import SURFACED, fly_cycle

    grid, mission = eddy_mission()
    flow = FlowField.from_grid(grid)
    w, g = mission.waypoints, mission.glide
    pct = []
    for k in range(len(w) - 1):
        track, code = fly_cycle(flow.u, flow.v, flow.times_s, flow.depths_m, flow.x0, flow.y0, flow.cell, flow.depth,
                                w.x_m[k], w.y_m[k], w.eta_s[k], math.radians(w.heading_deg[k]), w.dive_depth_m[k],
                                g.glide_ratio, g.speed_mps, 10.0, 1e6, flow.scale, True, 0.0, 0.0, 0.0)
        assert code == SURFACED
        pct.append(100 * math.hypot(track[-1, 1] - w.x_m[k + 1], track[-1, 2] - w.y_m[k + 1]) /
                   math.hypot(w.x_m[k + 1] - w.x_m[k], w.y_m[k + 1] - w.y_m[k]))
        # water frame: the cycle lasts h / (γ·Vg)
        assert track[-1, 0] - track[0, 0] == pytest.approx(w.dive_depth_m[k] / (g.glide_ratio * g.speed_mps),
                                                           rel=1e-9)
    assert np.median(pct) <= 1.0 and max(pct) <= 3.0


def test_open_loop_from_the_start_arrives_on_the_demo(tmp_path):
    assert run_cli("plan", "--out", tmp_path / "p", "--formats", "json", cwd=tmp_path).returncode == 0
    result = run_cli("simulate", tmp_path / "p", "--mode", "open-loop", "--out", tmp_path / "s")
    assert result.returncode == 0, result.stderr
    sim = json.loads((tmp_path / "s" / "sim.json").read_text())
    plan = json.loads((tmp_path / "p" / "plan.json").read_text())
    print(f"demo, open loop from the start in the plan's own currents: final error {sim['final_error_m']:.0f} m "
          f"on a {plan['distance_m'] / 1000:.0f} km route")
    assert sim["final_error_m"] <= 0.01 * plan["distance_m"]


def test_every_flown_v_clears_the_seabed():
    rng = np.random.default_rng(21)
    grid = synthetic_grid(40, 50, seed=7, islands="few", ratio=1.0, speed=0.35, keep=[(1, 1), (48, 38)])
    depth = np.where(grid.water, rng.uniform(150.0, 1400.0, grid.depth.shape), grid.depth)
    from dataclasses import replace

    grid = replace(grid, depth=depth)
    glide = GlideSettings(speed_mps=0.35, max_depth_m=800.0, bottom_clearance_m=30.0)
    path = plan_path(grid, (1, 1), (48, 38), 0.35, PlannerSpec("astar"))
    mission = plan_mission(grid, path, glide)
    w = mission.waypoints
    # re-fly every V with the RK4 above, densely, and look under every point of it
    for k in range(len(w) - 1):
        x, y = w.x_m[k], w.y_m[k]
        for frac in np.linspace(0.0, 1.0, 21):  # every ~200 m of a 4 km cycle, under 1 km cells
            if frac > 0:  # on by a twentieth of the cycle's time (the water frame: a twentieth of its dive)
                x, y = fly(grid, x, y, w.heading_deg[k], w.dive_depth_m[k] / 20, glide, dt=5.0)
            z = w.dive_depth_m[k] * (1 - abs(2 * frac - 1))  # the V in time: down at a fixed rate, back up
            fx = (x - grid.x[0]) / grid.cell_size_m + 0.5
            fy = (y - grid.y[0]) / grid.cell_size_m + 0.5
            under = min(grid.depth[int(np.floor(fy + oy)), int(np.floor(fx + ox))]
                        for ox in (-1e-6, 1e-6) for oy in (-1e-6, 1e-6))
            assert z <= under - glide.bottom_clearance_m + 1e-6, (k, frac)
    t = mission.trajectory
    assert t.z_m.max() <= glide.max_depth_m + 1e-9


def _old_rule_surfacings(grid, path, glide):
    """Today's rule, for comparison: one dive depth per leg, ε = min(λ, shallowest under the leg − clearance)."""
    from glidermission.plan.cellpath import route_line
    from glidermission.travel.legs import cut_legs, segment_depths

    line = route_line(grid, path, glide.speed_mps)
    legs = cut_legs(line, segment_depths(grid, line))
    total = 0
    for (a, b), shallowest in zip(legs.bounds, legs.shallowest_m):
        length = math.hypot(line.x_m[b] - line.x_m[a], line.y_m[b] - line.y_m[a])
        eps = min(glide.max_depth_m, shallowest - glide.bottom_clearance_m)
        total += math.ceil(length / (eps / glide.glide_ratio) - 1e-9)
    return total


def test_dives_follow_the_seabed_over_a_bank():
    u = np.zeros((5, 60))
    depth = np.full((5, 60), 4000.0)
    depth[:, 25:28] = 240.0  # a 240 m bank under the one long leg
    grid = make_grid(u, u, depth)
    glide = GlideSettings(speed_mps=0.3, max_depth_m=1000.0, bottom_clearance_m=10.0)
    path = plan_path(grid, (0, 2), (59, 2), 0.3, PlannerSpec("astar"))
    mission = plan_mission(grid, path, glide)
    w = mission.waypoints
    before = _old_rule_surfacings(grid, path, glide)
    now = len(w) - 1
    print(f"a 240 m bank under a 59 km leg: {before} cycles with one dive depth per leg, {now} now")
    assert now < before / 2
    x = (w.x_m - grid.x[0]) / 1000.0
    over = (x[1:] > 24.5) & (x[:-1] < 27.5)  # cycles whose span meets the bank's cells
    assert np.all(w.dive_depth_m[:-1][over] <= 230.0 + 1e-6)
    assert np.all(w.dive_depth_m[:-1][~over] > 230.0)  # deep water gets deep dives
    assert w.dive_depth_m[:-1].max() == pytest.approx(1000.0, rel=1e-6)


def test_the_cli_says_which_glide_frame(tmp_path):
    grid = georeference(synthetic_grid(20, 30, seed=1, islands="none", ratio=0.5, speed=0.3, keep=[(1, 1), (28, 18)]),
                        24.0, 125.0)
    write_grid(grid, tmp_path / "g.nc")
    docs = {}
    for frame in ("water", "ground"):
        result = run_cli("plan", "--grid", tmp_path / "g.nc", "--start-cell", "1,1", "--goal-cell", "28,18",
                         "--glide-frame", frame, "--out", tmp_path / frame, "--formats", "json")
        assert result.returncode == 0, result.stderr
        docs[frame] = json.loads((tmp_path / frame / "plan.json").read_text())
    for frame, doc in docs.items():
        assert doc["vehicle"]["glide_frame"] == frame and doc["summary"]["glide_frame"] == frame
        w = doc["waypoints"]
        for a, b in zip(w[:-1], w[1:]):
            chord = math.hypot(b["x_m"] - a["x_m"], b["y_m"] - a["y_m"])
            if frame == "water":  # h = γ·Vg·T
                assert a["dive_depth_m"] == pytest.approx(0.2 * 0.3 * (b["eta_s"] - a["eta_s"]), rel=1e-9)
            else:  # h = γ × the distance between surfacings
                assert a["dive_depth_m"] == pytest.approx(0.2 * chord, rel=1e-5)
    bad = run_cli("plan", "--grid", tmp_path / "g.nc", "--start-cell", "1,1", "--goal-cell", "28,18",
                  "--glide-frame", "air", "--out", tmp_path / "bad")
    assert bad.returncode == 2 and "--glide-frame" in bad.stderr
