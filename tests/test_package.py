"""A plan folder is a mission package: plan.json reads back exactly, and a moved folder with its inputs gone is
still simulated and flown, with the vehicle settings it was planned for."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from dataclasses import fields, replace
from pathlib import Path

import linkkit
import netCDF4
import numpy as np
import pytest
from conftest import invoke, make_grid, reported, run_cli

import glidermission
from glidermission.export.plan_json import read_plan_package
from glidermission.ocean import write_grid
from glidermission.ocean.synthetic import georeference, synthetic_grid
from glidermission.travel import GlideSettings, plan_mission

DATA = glidermission.__file__.replace("__init__.py", "missions/data")


def _equal(a, b, where=""):
    """Dataclasses equal field by field, arrays element by element (NaN equal to NaN)."""
    if hasattr(a, "__dataclass_fields__"):
        assert type(a) is type(b), where
        for f in fields(a):
            _equal(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        assert np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True), where
        assert np.asarray(a).dtype.kind == np.asarray(b).dtype.kind, where
    else:
        assert a == b, (where, a, b)


@pytest.fixture(scope="module")
def moved(tmp_path_factory):
    """The demo planned from copies of its data files, the folder moved away and the copies deleted."""
    base = tmp_path_factory.mktemp("package")
    inputs = base / "inputs"
    inputs.mkdir()
    currents = Path(shutil.copy(f"{DATA}/oscar_currents_final_20160126.nc", inputs))
    bathymetry = Path(shutil.copy(f"{DATA}/etopo5_taiwan.cdf", inputs))
    result = run_cli("plan", "--currents", currents, "--bathymetry", bathymetry, "--bbox", "121,21,124.8,25.6",
                     "--start", "21.5,122.8", "--goal", "24.1,123.3", "--speed", "0.3", "--min-dive-depth", "50",
                     "--out", base / "made", "--formats", "json,waypoints")
    assert result.returncode == 0, result.stderr
    from glidermission.usecases.planning import plan
    from glidermission.usecases.spec import Endpoint, MissionSpec, resolve

    planned = plan(resolve(MissionSpec(), {
        ("environment", "currents"): currents, ("environment", "bathymetry"): bathymetry,
        ("environment", "bbox"): (121.0, 21.0, 124.8, 25.6), ("route", "start"): Endpoint(latlon=(21.5, 122.8)),
        ("route", "goal"): Endpoint(latlon=(24.1, 123.3)), ("vehicle", "min_dive_depth_m"): 50.0}))
    shutil.move(base / "made", base / "elsewhere")
    shutil.rmtree(inputs)
    return base / "elsewhere", planned


def test_plan_json_reads_back_exactly_what_was_planned(moved):
    folder, planned = moved
    package = read_plan_package(folder)
    _equal(package.mission, planned.mission, "mission")
    _equal(package.path.cells, planned.path.cells, "path.cells")
    assert package.path.travel_time_s == planned.path.travel_time_s
    assert (package.start_cell, package.goal_cell) == (planned.start_cell, planned.goal_cell)
    assert package.vehicle == planned.vehicle and package.vehicle.min_dive_depth_m == 50.0
    assert package.planner == planned.planner and package.start_time == planned.start_time
    assert package.environment == planned.environment
    assert not package.environment.currents.exists()  # provenance only: the input is gone


def test_the_folder_holds_the_grid_it_was_planned_on(moved):
    folder, planned = moved
    doc = json.loads((folder / "plan.json").read_text())
    assert doc["grid"]["file"] == "grid.nc" and "/" not in doc["grid"]["file"]
    with netCDF4.Dataset(folder / "grid.nc") as ds:  # read by another library
        assert np.array_equal(np.ma.filled(ds["u"][:], np.nan), planned.grid.u, equal_nan=True)
        assert np.array_equal(np.ma.filled(ds["depth"][:], np.nan), planned.grid.depth, equal_nan=True)
        assert ds.crs == planned.grid.crs


def test_a_moved_folder_without_its_inputs_is_simulated(moved, tmp_path):
    folder, _ = moved
    result = run_cli("simulate", folder, "--out", tmp_path / "sim")
    assert result.returncode == 0, result.stderr
    sim = json.loads((tmp_path / "sim" / "sim.json").read_text())
    assert sim["arrived"] and sim["final_error_m"] < 1000.0


def test_a_plan_folder_missing_its_grid_says_so(moved, tmp_path):
    folder, _ = moved
    broken = tmp_path / "broken"
    shutil.copytree(folder, broken)
    (broken / "grid.nc").unlink()
    result = run_cli("simulate", broken)
    assert result.returncode == 2 and "grid.nc is missing" in result.stderr
    assert len(reported(result.stderr)) == 1


def test_a_moved_folder_without_its_inputs_is_flown_by_the_vehicle(moved, tmp_path):
    folder, _ = moved
    port = linkkit.free_port()
    log = tmp_path / "vehicle.mcap"
    proc = subprocess.Popen([sys.executable, "-m", "glidermission", "vehicle", "--plan", str(folder), "--listen",
                             f"udpin:127.0.0.1:{port}", "--speedup", "100000", "--log", str(log)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert "simulated glider" in proc.stdout.readline()
        result = run_cli("upload", folder, "--to", f"udpout:127.0.0.1:{port}", "--monitor", "--record",
                         tmp_path / "telemetry.mcap", timeout=180)
    finally:
        proc.terminate()
        proc.communicate(timeout=20)
    assert result.returncode == 0, result.stderr
    assert "mission complete" in result.stdout
    dives = _vehicle_dives(log)
    assert dives and min(dives) >= 50.0 - 1e-9


def _vehicle_dives(log) -> list[float]:
    from mcap.reader import make_reader

    with open(log, "rb") as f:
        return [json.loads(m.data)["dive_depth_m"] for _, c, m in make_reader(f).iter_messages()
                if c.topic == "/vehicle/commands"]


@pytest.fixture(scope="module")
def short_legs(tmp_path_factory):
    """100 m cells among islands: legs of a cell or two, where h/f = 0.2 alone would give dives of 20-40 m."""
    base = tmp_path_factory.mktemp("short")
    grid = georeference(synthetic_grid(40, 50, seed=3, islands="many", ratio=0.3, speed=0.3, cell_size_m=100.0,
                                       keep=[(2, 2), (47, 37)]), 24.0, 125.0)
    write_grid(grid, base / "short.nc")
    write_grid(replace(grid, u=0.7 * grid.u, v=0.7 * grid.v), base / "truth.nc")  # what the vehicle really meets
    result = run_cli("plan", "--grid", base / "short.nc", "--start-cell", "2,2", "--goal-cell", "47,37", "--speed",
                     "0.3", "--min-dive-depth", "50", "--bottom-clearance", "10", "--out", base / "plan",
                     "--formats", "json,waypoints", "--neighbours", "8", "--refine", "off")  # the paper's short legs
    assert result.returncode == 0, result.stderr
    plan = json.loads((base / "plan" / "plan.json").read_text())
    assert min(w["dive_depth_m"] for w in plan["waypoints"][:-1]) >= 50.0 - 1e-9  # travel honours it too
    return base


def test_closed_loop_simulation_never_dives_shallower_than_the_minimum(short_legs, tmp_path):
    result = run_cli("simulate", short_legs / "plan", "--truth-currents", short_legs / "truth.nc", "--out",
                     tmp_path / "s")
    assert result.returncode == 0, result.stderr
    sim = json.loads((tmp_path / "s" / "sim.json").read_text())
    commands = [s["command"] for s in sim["surfacings"] if s["command"] is not None]
    assert sim["arrived"] and commands and min(c["dive_depth_m"] for c in commands) >= 50.0 - 1e-9


@pytest.mark.parametrize(("minimum", "expected"), [(50.0, 50.0), (10.0, 0.2 * 100.0)])
def test_the_closed_loop_pilot_keeps_the_missions_minimum_dive(minimum, expected):
    """100 m short of the goal in still water, h/f = 0.2 alone would dive 20 m: the pilot dives the mission's
    minimum when that is deeper (the simulator used to fall back to 10 m whatever the mission said)."""
    from glidermission.ocean.flow import FlowField
    from glidermission.plan.cellpath import timed
    from glidermission.sim.commander import ClosedLoop

    n = 20
    still = make_grid(np.zeros((3, n)), np.zeros((3, n)), np.full((3, n), 2000.0))
    glide = GlideSettings(speed_mps=0.3, min_dive_depth_m=minimum)
    cells = np.array([[x, 1] for x in range(n)])
    mission = plan_mission(still, timed(still, "astar", cells, 0.3, 0.0, 0), glide)
    pilot = ClosedLoop(mission, FlowField.from_grid(still), acceptance_m=50.0)
    goal_x, goal_y = mission.waypoints.x_m[-1], mission.waypoints.y_m[-1]
    pilot.target = len(mission.waypoints) - 1
    command = pilot.issue(1, goal_x - 100.0, goal_y, 0.0)
    assert command is not None and command.target == len(mission.waypoints) - 1
    assert command.dive_depth_m == pytest.approx(expected, rel=1e-6)


def test_the_vehicle_never_dives_shallower_than_its_minimum(short_legs, tmp_path):
    """A vehicle set up with --min-dive-depth 50 in other currents than the plan's."""
    port = linkkit.free_port()
    log = tmp_path / "vehicle.mcap"
    proc = subprocess.Popen([sys.executable, "-m", "glidermission", "vehicle", "--grid", str(short_legs / "truth.nc"),
                             "--min-dive-depth", "50", "--listen", f"udpin:127.0.0.1:{port}", "--speedup", "100000",
                             "--log", str(log)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert "simulated glider" in proc.stdout.readline()
        result = run_cli("upload", short_legs / "plan", "--to", f"udpout:127.0.0.1:{port}", "--monitor", "--record",
                         tmp_path / "telemetry.mcap", timeout=180)
    finally:
        proc.terminate()
        proc.communicate(timeout=20)
    assert result.returncode == 0, result.stderr
    dives = _vehicle_dives(log)
    assert dives and min(dives) >= 50.0 - 1e-9


@pytest.mark.parametrize("tamper, said", [
    (lambda text: text.replace('"travel_time_s": ', '"travel_time_s": NaN, "was": ', 1), "NaN is not a number"),
    (lambda text: text.replace('"distance_m": ', '"distance_m": Infinity, "was": ', 1), "Infinity is not a number"),
    (lambda text: text.replace('"spec": {', '"spec": {"turbo": true, ', 1), "turbo"),
])
def test_a_tampered_plan_json_is_one_line_for_every_reader(moved, tmp_path, tamper, said):
    """NaN, Infinity (Python's json takes both) and unknown keys: refused in one line by simulate and export."""
    import shutil

    folder = tmp_path / "plan"
    shutil.copytree(moved[0], folder)
    plan = folder / "plan.json"
    plan.write_text(tamper(plan.read_text()))
    for command in (["simulate", folder], ["export", folder, "--formats", "kml"]):
        result = invoke(*command)
        lines = reported(result.stderr)
        assert result.returncode == 2 and len(lines) == 1 and said in lines[0], (command, result.stderr)
    assert not (folder / "plan.kml").exists()


def test_a_grid_of_another_sea_swapped_into_a_plan_folder_is_refused(moved, tmp_path):
    """The same number of cells, 40 km further east (written by xarray): not the grid the plan was made on."""
    import xarray as xr

    folder = tmp_path / "swapped"
    shutil.copytree(moved[0], folder)
    with xr.open_dataset(folder / "grid.nc") as grid:
        other = grid.load()
    other = other.assign_coords(x=other["x"] + 40_000.0)
    (folder / "grid.nc").unlink()
    other.to_netcdf(folder / "grid.nc")
    result = invoke("simulate", folder)
    lines = reported(result.stderr)
    assert result.returncode == 2 and len(lines) == 1 and "not the grid plan.json was planned on" in lines[0], lines
