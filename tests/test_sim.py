"""The simulated surfacing loop: analytic drift, still water, closed vs open loop, grounding, replay."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import reported, run_cli, write_grid_nc

import glidermission
from glidermission.ocean import write_grid
from glidermission.ocean.flow import FlowField
from glidermission.ocean.synthetic import georeference, synthetic_grid
from glidermission.travel.glide import SURFACED, fly_cycle

DATA = Path(glidermission.__file__).parent / "missions" / "data"


def analytic_flow(u_fn, v_fn, n=200, cell=1000.0) -> FlowField:
    x = (np.arange(n) - n // 2) * cell
    xx, yy = np.meshgrid(x, x)
    return FlowField(x0=float(x[0]), y0=float(x[0]), cell=cell, times_s=np.array([0.0]), depths_m=np.array([0.0]),
                     u=u_fn(xx, yy)[None, None], v=v_fn(xx, yy)[None, None], depth=np.full((n, n), 5000.0))


def drift(flow: FlowField, x: float, y: float, dive: float = 400.0, ratio: float = 0.2):
    samples, code = fly_cycle(flow.u, flow.v, flow.times_s, flow.depths_m, flow.x0, flow.y0, flow.cell, flow.depth,
                              x, y, 0.0, 0.0, dive, ratio, 0.0, 10.0, 1e7, 1.0, False, 0.0, 0.0, 0.0)
    assert code == SURFACED
    return samples


def test_passive_drift_in_a_uniform_flow_is_the_analytic_line():
    flow = analytic_flow(lambda x, y: 0.3 + 0 * x, lambda x, y: -0.2 + 0 * x)
    s = drift(flow, 1000.0, 2000.0)
    t = s[:, 0]
    np.testing.assert_allclose(s[:, 1], 1000.0 + 0.3 * t, rtol=1e-6)
    np.testing.assert_allclose(s[:, 2], 2000.0 - 0.2 * t, rtol=1e-6)
    # the cycle ends after f = h / glide ratio metres over the ground
    assert math.hypot(s[-1, 1] - 1000.0, s[-1, 2] - 2000.0) == pytest.approx(400.0 / 0.2, rel=1e-9)
    assert s[:, 3].max() == pytest.approx(400.0, rel=1e-3)


def test_passive_drift_in_solid_body_rotation_follows_the_circle():
    omega = 2e-5  # rad/s: one turn in 3.6 days
    flow = analytic_flow(lambda x, y: -omega * y, lambda x, y: omega * x)
    r0 = 30_000.0
    s = drift(flow, r0, 0.0, dive=2000.0, ratio=0.05)  # 40 km along the circle, about a fifth of a turn
    t = s[:, 0]
    expected_x = r0 * np.cos(omega * t)
    expected_y = r0 * np.sin(omega * t)
    err = np.hypot(s[:, 1] - expected_x, s[:, 2] - expected_y)
    assert err.max() / r0 < 1e-6
    assert omega * t[-1] > 1.0


@pytest.fixture(scope="module")
def still_plan(tmp_path_factory):
    d = tmp_path_factory.mktemp("still")
    grid = georeference(synthetic_grid(30, 40, seed=1, islands="few", ratio=0.0, speed=0.3, keep=[(1, 1), (37, 27)]),
                        24.0, 125.0)
    write_grid(grid, d / "still.nc")
    result = run_cli("plan", "--grid", d / "still.nc", "--start-cell", "1,1", "--goal-cell", "37,27", "--speed", "0.3",
                     "--out", d / "plan", "--formats", "json")
    assert result.returncode == 0, result.stderr
    return d


@pytest.mark.parametrize("mode", ["closed-loop", "open-loop"])
def test_still_water_surfaces_on_every_planned_waypoint(still_plan, mode):
    out = still_plan / mode
    result = run_cli("simulate", still_plan / "plan", "--mode", mode, "--out", out)
    assert result.returncode == 0, result.stderr
    sim = json.loads((out / "sim.json").read_text())
    plan = json.loads((still_plan / "plan" / "plan.json").read_text())
    assert sim["arrived"] and len(sim["surfacings"]) == len(plan["waypoints"])
    for s, w in zip(sim["surfacings"], plan["waypoints"]):
        assert s["error_m"] < 1.0
        assert math.hypot(s["actual"]["x_m"] - w["x_m"], s["actual"]["y_m"] - w["y_m"]) < 1.0
        assert s["t_s"] == pytest.approx(w["eta_s"], abs=1.0)
    planned = plan["trajectory"]
    track = sim["track"]
    for key in ("x_m", "y_m", "z_m"):
        flown = np.interp(planned["t_s"], track["t_s"], track[key])
        assert np.abs(flown - np.array(planned[key])).max() < 1.0, key


def test_closed_loop_in_a_smooth_field_with_islands_arrives_near_the_plan_time(tmp_path):
    grid = georeference(synthetic_grid(60, 80, seed=4, islands="few", ratio=0.8, speed=0.4,
                                       keep=[(2, 2), (77, 57)]), 24.0, 125.0)
    write_grid(grid, tmp_path / "smooth.nc")
    assert run_cli("plan", "--grid", tmp_path / "smooth.nc", "--start-cell", "2,2", "--goal-cell", "77,57",
                   "--speed", "0.4", "--out", tmp_path / "p", "--formats", "json").returncode == 0
    result = run_cli("simulate", tmp_path / "p", "--out", tmp_path / "s")
    assert result.returncode == 0, result.stderr
    sim = json.loads((tmp_path / "s" / "sim.json").read_text())
    ratio = sim["duration_s"] / sim["planned_travel_time_s"]
    print(f"closed loop in the plan's own field: final error {sim['final_error_m']:.0f} m, "
          f"flown/planned duration {ratio:.3f}")
    assert sim["arrived"] and sim["final_error_m"] <= 1000.0
    assert abs(ratio - 1.0) < 0.10


def test_closed_loop_arrives_where_open_loop_misses_when_truth_differs(tmp_path):
    plan = tmp_path / "plan"
    assert run_cli("plan", "--out", plan, "--formats", "json", cwd=tmp_path).returncode == 0
    truth = DATA / "oscar_currents_final_20160205.nc"  # ten days later, as in the paper
    errors = {}
    for mode in ("open-loop", "closed-loop"):
        result = run_cli("simulate", plan, "--mode", mode, "--truth-currents", truth, "--out", tmp_path / mode)
        errors[mode] = json.loads((tmp_path / mode / "sim.json").read_text())
        assert result.returncode == (0 if errors[mode]["arrived"] else 1), result.stderr  # 1: did not arrive
    print(f"final error with truth = 5 Feb currents: open loop {errors['open-loop']['final_error_m']:.0f} m, "
          f"closed loop {errors['closed-loop']['final_error_m']:.0f} m")
    assert errors["closed-loop"]["arrived"] and not errors["open-loop"]["arrived"]
    assert errors["open-loop"]["final_error_m"] > 10 * errors["closed-loop"]["final_error_m"]


def test_a_raised_seabed_in_the_truth_grounds_the_vehicle(tmp_path):
    u = np.zeros((5, 30))
    depth = np.full((5, 30), 3000.0)
    write_grid_nc(tmp_path / "plan.nc", u, u, depth)
    assert run_cli("plan", "--grid", tmp_path / "plan.nc", "--start-cell", "0,2", "--goal-cell", "29,2", "--speed",
                   "0.3", "--out", tmp_path / "p", "--formats", "json").returncode == 0
    raised = depth.copy()
    raised[:, 8:12] = 120.0  # a ridge the forecast did not know
    write_grid_nc(tmp_path / "truth.nc", u, u, raised)
    result = run_cli("simulate", tmp_path / "p", "--mode", "open-loop", "--grid", tmp_path / "truth.nc",
                     "--out", tmp_path / "s")
    assert result.returncode == 1 and "did not arrive" in result.stdout, result.stderr  # the mission failed
    sim = json.loads((tmp_path / "s" / "sim.json").read_text())
    assert sim["outcome"] == "grounded" and not sim["arrived"]
    assert any(e["kind"] == "grounded" for e in sim["events"])
    track = sim["track"]
    x = np.array(track["x_m"])
    z = np.array(track["z_m"])
    under = np.where((x >= 7500) & (x < 11500), 120.0, 3000.0)
    assert np.all(z <= under + 1e-6)
    # it ran into the ridge's flank at depth: the run ends at the wall, not inside it
    assert x[-1] == pytest.approx(7500.0, abs=5.0) and z[-1] > 120.0
    assert "grounded" in result.stdout


def test_replay_reproduces_the_run_exactly(tmp_path):
    plan = tmp_path / "plan"
    assert run_cli("plan", "--out", plan, "--formats", "json", cwd=tmp_path).returncode == 0
    first = run_cli("simulate", plan, "--current-noise", "0.05", "--seed", "3", "--out", tmp_path / "run")
    assert first.returncode == 0, first.stderr
    again = run_cli("simulate", "--replay", tmp_path / "run" / "sim.json")
    assert again.returncode == 0, again.stderr
    a = json.loads((tmp_path / "run" / "sim.json").read_text())
    b = json.loads((tmp_path / "run" / "replay" / "sim.json").read_text())
    assert a["track"] == b["track"] and a["surfacings"] == b["surfacings"]
    assert {p.name for p in (tmp_path / "run").iterdir()} >= {"sim.json", "sim.mcap", "sim.rrd"}


def test_sim_outputs_read_back(tmp_path, still_plan):
    from mcap.reader import make_reader

    out = still_plan / "closed-loop"
    if not (out / "sim.mcap").exists():
        assert run_cli("simulate", still_plan / "plan", "--out", out).returncode == 0
    with open(out / "sim.mcap", "rb") as f:
        topics = {c.topic for _, c, _ in make_reader(f, validate_crcs=True).iter_messages()}
    assert {"/sim/fixes", "/sim/track", "/sim/commands", "/log"} <= topics
    import subprocess
    import sys

    rerun = str(Path(sys.executable).with_name("rerun"))
    assert subprocess.run([rerun, "rrd", "verify", str(out / "sim.rrd")], capture_output=True).returncode == 0


def test_simulate_bad_input(tmp_path):
    result = run_cli("simulate", tmp_path)
    assert result.returncode == 2 and "plan.json" in result.stderr
    result = run_cli("simulate", "--replay", tmp_path / "none.json")
    assert result.returncode == 2 and "no such" in result.stderr


def test_a_current_changing_in_time_is_interpolated_linearly():
    n, cell, span = 100, 1000.0, 20000.0
    x = (np.arange(n) - n // 2) * cell
    u = np.stack([np.full((n, n), 0.1), np.full((n, n), 0.3)])[:, None]
    flow = FlowField(x0=float(x[0]), y0=float(x[0]), cell=cell, times_s=np.array([0.0, span]),
                     depths_m=np.array([0.0]), u=u, v=np.zeros_like(u), depth=np.full((n, n), 5000.0))
    s = drift(flow, 0.0, 0.0, dive=400.0, ratio=0.2)
    t = s[:, 0]
    assert t[-1] < span
    np.testing.assert_allclose(s[:, 1], 0.1 * t + 0.5 * (0.2 / span) * t**2, rtol=1e-6, atol=1e-6)


def test_a_current_changing_with_depth_is_felt_on_the_dive():
    n, cell = 100, 1000.0
    x = (np.arange(n) - n // 2) * cell
    u = np.stack([np.full((n, n), 0.2), np.full((n, n), 0.6)])[None]  # 0.2 m/s at the surface, 0.6 at 1000 m
    flow = FlowField(x0=float(x[0]), y0=float(x[0]), cell=cell, times_s=np.array([0.0]),
                     depths_m=np.array([0.0, 1000.0]), u=u, v=np.zeros_like(u), depth=np.full((n, n), 5000.0))
    dive, ratio = 500.0, 0.2
    s = drift(flow, 0.0, 0.0, dive=dive, ratio=ratio)
    # down and up at dz/ds = 2·ratio through u(z) = 0.2 + 0.0004 z: T = 2 ∫ dz / (2·ratio·u(z))
    expected = 2 * math.log((0.2 + 0.0004 * dive) / 0.2) / (0.0004 * 2 * ratio)
    assert s[-1, 0] == pytest.approx(expected, rel=1e-4)
    assert s[-1, 1] == pytest.approx(dive / ratio, rel=1e-9)


def test_simulate_flies_through_every_snapshot_of_the_truth_file(tmp_path):
    import layouts

    def changing(lat, lon, i):
        return 0.05 + 0.2 * i + 0 * lat, 0.0 * lat

    currents = layouts.copernicus(tmp_path / "c.nc", changing, lambda z: np.ones_like(z), lat=(22.0, 24.0),
                                  lon=(122.0, 124.5), hours=(579144.0, 579168.0, 579192.0, 579216.0))
    bathy = layouts.gebco(tmp_path / "g.nc", lambda la, lo: 3000.0 + 0 * la, lat=(21.5, 24.5), lon=(121.5, 125.0))
    env = ["--currents", currents, "--bathymetry", bathy, "--bbox", "122.2,22.5,124.2,23.5", "--cell-size", "2000"]
    assert run_cli("plan", *env, "--start", "23.0,122.4", "--goal", "23.0,124.0", "--speed", "0.4", "--out",
                   tmp_path / "p", "--formats", "json").returncode == 0
    moving = run_cli("simulate", tmp_path / "p", "--mode", "open-loop", "--truth-currents", currents,
                     "--out", tmp_path / "moving")
    pinned = run_cli("simulate", tmp_path / "p", "--mode", "open-loop", "--truth-currents", currents,
                     "--time", "2016-01-26T00:00:00Z", "--out", tmp_path / "pinned")
    a = json.loads((tmp_path / "moving" / "sim.json").read_text())
    b = json.loads((tmp_path / "pinned" / "sim.json").read_text())
    assert moving.returncode == (0 if a["arrived"] else 1) and pinned.returncode == (0 if b["arrived"] else 1), \
        moving.stderr + pinned.stderr
    assert b["final_error_m"] < 1000.0  # the plan's own snapshot: open loop lands
    assert a["duration_s"] < 0.8 * b["duration_s"]  # the eastward current grew day by day: sooner there


@pytest.mark.parametrize(("given", "said"), [("100,0", "shallowest first"), ("a,b", "separated by commas"),
                                              ("-5,10", "zero or more")])
def test_truth_depths_that_are_not_levels_are_one_line_exit_2(still_plan, given, said):
    from conftest import invoke

    result = invoke("simulate", still_plan / "plan", "--truth-depths", given, "--out", still_plan / "bad")
    assert result.returncode == 2 and said in result.stderr and len(reported(result.stderr)) == 1
    assert not (still_plan / "bad").exists()
