"""plan.json round-trips: what a plan folder says of its inputs, route and sea is what reading it gives back."""

from __future__ import annotations

import tempfile
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
import pytest
from conftest import run_cli, write_grid_nc
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from glidermission.export.plan_json import read_plan_package
from glidermission.ocean.spec import EnvironmentSpec
from glidermission.usecases.planning import write_package

names = st.text(alphabet="abcdefghijklmnopqrstuvwxyz_", min_size=1, max_size=8)
paths = st.one_of(st.none(), names.map(lambda n: Path("/data") / f"{n}.nc"))
environments = st.builds(
    EnvironmentSpec,
    grid=paths, currents=paths, bathymetry=paths,
    bbox=st.one_of(st.none(), st.tuples(*[st.floats(-180, 180, allow_nan=False)] * 4)),
    cell_size_m=st.floats(1.0, 1e5, allow_nan=False),
    time=st.one_of(st.none(), st.just("2016-01-26T00:00:00Z/")),
    time_interp=st.sampled_from(["nearest", "linear"]),
    current_depth=st.one_of(st.none(), st.just("mean:100")),
    current_ratio=st.one_of(st.none(), st.floats(0, 3, allow_nan=False)),
    crs=st.one_of(st.none(), st.just("+proj=aeqd +lat_0=23 +lon_0=122")),
    time_varying=st.booleans(),
    fill_currents=st.sampled_from(["nearest", "zero", "none"]),
    fill_distance_m=st.floats(0, 2e5, allow_nan=False),
    bathymetry_var=st.one_of(st.none(), names),
    bathymetry_positive=st.sampled_from([None, "up", "down"]),
    currents_var=st.one_of(st.none(), st.tuples(names, names)),
)


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    folder = tmp_path_factory.mktemp("rt")
    depth = np.full((10, 14), 300.0)
    depth[4, 2:9] = 15.0  # too shallow: the route goes round
    grid = write_grid_nc(folder / "g.nc", np.full((10, 14), 0.1), np.zeros((10, 14)), depth)
    out = folder / "plan"
    ran = run_cli("plan", "--grid", grid, "--start-cell", "1,1", "--goal-cell", "12,8", "--formats", "json",
                  "--out", out)
    assert ran.returncode == 0, ran.stderr
    return read_plan_package(out)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(env=environments)
def test_every_environment_field_survives_plan_json(planned, env):
    with tempfile.TemporaryDirectory() as folder:
        write_package(replace(planned, environment=env), ("json",), Path(folder) / "p")
        back = read_plan_package(Path(folder) / "p")
    for f in fields(EnvironmentSpec):
        assert getattr(back.environment, f.name) == getattr(env, f.name), f.name


def test_the_route_and_the_sea_survive_plan_json(planned, tmp_path):
    write_package(planned, ("json",), tmp_path / "again")
    back = read_plan_package(tmp_path / "again")
    assert back.start_snap == planned.start_snap and back.goal_snap == planned.goal_snap
    assert back.grid.min_depth_m == planned.grid.min_depth_m == 20.0
    assert back.grid.too_shallow_cells == planned.grid.too_shallow_cells == 7
    np.testing.assert_array_equal(back.path.cells, planned.path.cells)
    assert back.path.travel_time_s == planned.path.travel_time_s


def test_a_time_varying_plan_reads_back_as_time_varying(tmp_path):
    series = tmp_path / "series.nc"
    import netCDF4

    with netCDF4.Dataset(series, "w") as ds:
        ds.createDimension("time", 2)
        ds.createDimension("y", 6)
        ds.createDimension("x", 8)
        ds.createVariable("x", "f8", ("x",))[:] = np.arange(8) * 1000.0
        ds.createVariable("y", "f8", ("y",))[:] = np.arange(6) * 1000.0
        t = ds.createVariable("time", "f8", ("time",))
        t.units = "hours since 2016-01-26 00:00:00"
        t[:] = [0.0, 24.0]
        for name in ("u", "v"):
            ds.createVariable(name, "f8", ("time", "y", "x"))[:] = np.zeros((2, 6, 8))
        ds.createVariable("depth", "f8", ("y", "x"))[:] = np.full((6, 8), 500.0)
        ds.cell_size_m = 1000.0
    out = tmp_path / "tv"
    ran = run_cli("plan", "--grid", series, "--time-varying", "--start-cell", "0,0", "--goal-cell", "7,5",
                  "--formats", "json", "--out", out)
    assert ran.returncode == 0, ran.stderr
    assert read_plan_package(out).environment.time_varying is True


@pytest.mark.parametrize("command", [["plan"], ["ensemble", "--perturb", "2", "--current-noise", "0.01"]])
def test_a_bathymetry_alone_brings_no_demo_currents_to_any_command(command, tmp_path):
    from conftest import invoke

    etopo5 = Path(__file__).parents[1] / "src" / "glidermission" / "missions" / "data" / "etopo5_taiwan.cdf"
    ran = invoke(*command, "--bathymetry", etopo5, "--out", tmp_path / "o")
    assert ran.returncode == 2 and "no --currents given" in ran.stderr, ran.stderr
    assert not (tmp_path / "o").exists()


truths = st.builds(
    __import__("glidermission.ocean.spec", fromlist=["TruthSpec"]).TruthSpec,
    currents=paths, grid=paths, bathymetry=paths, time=st.one_of(st.none(), st.just("2016-01-27T00:00:00Z")),
    time_interp=st.sampled_from(["nearest", "linear"]), current_depth=st.one_of(st.none(), st.just("50")),
    depths_m=st.lists(st.floats(0, 1000, allow_nan=False), max_size=3).map(lambda d: tuple(sorted(d))),
    current_noise_mps=st.floats(0, 0.5, allow_nan=False), seed=st.integers(0, 2**31))


@pytest.fixture(scope="module")
def simulated(planned, tmp_path_factory):
    from glidermission.usecases.sim_spec import SimRequest
    from glidermission.usecases.simulation import run_simulation

    folder = tmp_path_factory.mktemp("sim")
    write_package(planned, ("json",), folder / "plan")
    return run_simulation(SimRequest(plan=folder / "plan"))


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(truth=truths, mode=st.sampled_from(["closed-loop", "open-loop"]), dt=st.floats(0.5, 60, allow_nan=False),
       every=st.one_of(st.none(), st.sampled_from(["surfacing", "6h"])))
def test_a_simulation_reads_back_from_sim_json_as_it_was_asked(simulated, truth, mode, dt, every):
    import json

    from glidermission.usecases.sim_json import read_replay, sim_document
    from glidermission.usecases.sim_spec import ReplanSpec

    replan = None if every is None else ReplanSpec((Path("/data/f1.nc"),), every)
    request = replace(simulated.request, truth=truth, mode=mode, dt=dt, replan=replan)
    sim = replace(simulated, request=request)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "sim.json"
        path.write_text(json.dumps(sim_document(sim)))
        back = read_replay(path)
    assert back.request == replace(request, plan=(request.plan / "plan.json").resolve())
    assert back.fingerprint == sim.fingerprint is not None
    assert back.commands == [s.command for s in sim.run.surfacings if s.command is not None]


maybe_time = st.one_of(st.none(), st.floats(1.0, 1e7, allow_nan=False))
member_runs = st.builds(
    __import__("glidermission.usecases.ensemble_results", fromlist=["MemberRun"]).MemberRun,
    member=st.integers(0, 5), depart_utc=st.sampled_from(["2016-01-26T00:00:00Z", "2016-01-26T06:00:00Z"]),
    worker=st.sampled_from(["tcp://127.0.0.1:1", "local"]), feasible=st.booleans(), travel_time_s=maybe_time,
    distance_m=maybe_time, surfacings=st.one_of(st.none(), st.integers(1, 500)), note=names,
    cells=st.one_of(st.none(), st.lists(st.tuples(st.integers(0, 99), st.integers(0, 99)), min_size=1,
                                        max_size=5).map(lambda c: np.array(c, dtype=np.int64))),
).filter(lambda r: not r.feasible or r.travel_time_s is not None)  # a feasible route has a time


@settings(max_examples=40, deadline=None)
@given(runs=st.lists(member_runs, min_size=1, max_size=6), robust=st.booleans())
def test_an_ensemble_reads_back_from_ensemble_json_as_it_was(runs, robust):
    import json
    from datetime import datetime

    from glidermission.plan.cellpath import CellPath
    from glidermission.usecases.ensemble import _summary
    from glidermission.usecases.ensemble_json import ensemble_document, read_ensemble
    from glidermission.usecases.ensemble_members import Member
    from glidermission.usecases.ensemble_results import Candidate, EnsembleResult, RobustChoice

    times = [datetime(2016, 1, 26), datetime(2016, 1, 26, 6)]
    summary = _summary(runs, times)
    choice = None
    if robust:
        path = CellPath(algorithm="astar", neighbours=8, cells=np.zeros((2, 2), np.int64), travel_time_s=1.0,
                        distance_m=1.0, runtime_s=0.0, expanded=1)
        choice = RobustChoice("member-1", times[0].strftime("%Y-%m-%dT%H:%M:%SZ"), 6, Candidate(1, 4, 3600.0),
                              (Candidate(1, 4, 3600.0), Candidate(2, 0, None)), path, None)
    result = EnsembleResult([Member(f"member-{i}", None) for i in range(6)], runs, times, summary, choice, (1, 2),
                            (30, 40))
    with tempfile.TemporaryDirectory() as folder:
        target = Path(folder) / "ensemble.json"
        target.write_text(json.dumps(ensemble_document(result)))
        back = read_ensemble(target)
    assert back.members == tuple(m.name for m in result.members) and (back.start, back.goal) == ((1, 2), (30, 40))
    assert back.summary == summary
    for a, b in zip(back.runs, runs, strict=True):
        assert replace(a, cells=None) == replace(b, cells=None)
        assert (a.cells is None and b.cells is None) or np.array_equal(a.cells, b.cells)
    if choice is None:
        assert back.robust is None
    else:
        assert (back.robust.name, back.robust.depart_utc, back.robust.members, back.robust.chosen,
                back.robust.candidates) == (choice.name, choice.depart_utc, choice.members, choice.chosen,
                                            choice.candidates)


vehicles = st.builds(
    lambda interval, climb, dwell: (interval, climb, dwell),
    st.one_of(st.none(), st.floats(600, 86400, allow_nan=False)), st.floats(0, 9.5, allow_nan=False),
    st.floats(0, 3600, allow_nan=False))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(schedule=vehicles, kinds=st.lists(st.sampled_from(["surfacing", "turn", "yo", "underwater_turn"]),
                                          min_size=0, max_size=40))
def test_the_surfacing_schedule_survives_plan_json(planned, schedule, kinds):
    """The vehicle's schedule, every waypoint's kind and its time at the surface read back exactly."""
    interval, climb, dwell = schedule
    m = planned.mission
    n = len(m.waypoints)
    kind = ("start",) + tuple((kinds * n)[:n - 2] if kinds else ["surfacing"] * (n - 2)) + ("goal",)
    stay = np.array([0.0] + [dwell if k in ("surfacing", "turn") else 0.0 for k in kind[1:-1]] + [0.0])
    vehicle = replace(planned.vehicle, surface_interval=interval, climb_depth_m=climb, surface_time=dwell)
    waypoints = replace(m.waypoints, kind=kind, surface_s=stay if stay.any() else None)
    package = replace(planned, vehicle=vehicle, mission=replace(m, waypoints=waypoints, glide=vehicle))
    with tempfile.TemporaryDirectory() as folder:
        write_package(package, ("json",), Path(folder) / "p")
        back = read_plan_package(Path(folder) / "p")
    assert back.vehicle == vehicle and back.mission.glide == vehicle
    assert back.mission.waypoints.kind == kind
    np.testing.assert_array_equal(back.mission.waypoints.dwell_s, stay)
    np.testing.assert_array_equal(back.mission.waypoints.surfaced, [k not in ("yo", "underwater_turn") for k in kind])
