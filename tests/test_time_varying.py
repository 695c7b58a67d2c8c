"""Currents that change in time: the time-dependent A* against an independent label-setting search written
here from the model, an analytic reversal, static files unchanged, grid-map files with time, departures."""

from __future__ import annotations

import json

import numpy as np
import oracle
import pytest
from conftest import invoke, random_field, reported, run_cli
from forecasts import SPEED, STEP, earliest_arrival, moving_jet, packed, series_grid, write_series_file

from glidermission.plan import PlannerSpec, plan_path


@pytest.mark.parametrize(("seed", "neighbours"), [(s, n) for n in (8, 16) for s in range(4)])
def test_time_dependent_astar_matches_label_setting(seed, neighbours):
    rng = np.random.default_rng(300 + seed)
    ny, nx = rng.integers(10, 20, 2)
    u, v, depth = moving_jet(rng, ny, nx, 4)
    times = np.array([0.0, 20000.0, 45000.0, 90000.0])
    grid = series_grid(u, v, depth, times)
    water = np.argwhere(grid.water)
    a, b = rng.choice(len(water), 2, replace=False)
    start, goal = tuple(int(c) for c in water[a][::-1]), tuple(int(c) for c in water[b][::-1])
    depart = 7000.0  # between snapshots
    want = earliest_arrival(packed(u), packed(v), depth, times, start, goal, depart, neighbours)
    if not np.isfinite(want):
        pytest.skip("unreachable for this seed")
    path = plan_path(grid, start, goal, SPEED, PlannerSpec("astar", neighbours=neighbours), depart_s=depart)
    assert path.graph_time_s == pytest.approx(want, rel=1e-9)
    assert path.fifo is not None and path.fifo.moves_checked > 0


def test_most_moving_jet_cases_are_reachable():
    found = 0
    for seed in range(4):
        rng = np.random.default_rng(300 + seed)
        ny, nx = rng.integers(10, 20, 2)
        u, v, depth = moving_jet(rng, ny, nx, 4)
        grid = series_grid(u, v, depth, [0.0, 20000.0, 45000.0, 90000.0])
        water = np.argwhere(grid.water)
        a, b = rng.choice(len(water), 2, replace=False)
        start, goal = tuple(int(c) for c in water[a][::-1]), tuple(int(c) for c in water[b][::-1])
        found += np.isfinite(earliest_arrival(packed(u), packed(v), depth, grid.series.times_s, start, goal,
                                              7000.0, 8))
    assert found >= 3


def test_a_uniform_current_that_reverses_at_a_known_time():
    """Vg = 0.5, an eastward 0.25 m/s until T, then westward 0.25: five moves at 0.75 m/s, then five at 0.25."""
    vg, c, cell = 0.5, 0.25, 1000.0
    reverse = 5 * cell / (vg + c) - 1.0  # just before the fifth move would depart
    shape = (1, 11)
    u = np.array([np.full(shape, c), np.full(shape, c), np.full(shape, -c)])
    grid = series_grid(u, np.zeros_like(u), np.full(shape, 100.0), [0.0, reverse, reverse + 1e-3])
    path = plan_path(grid, (0, 0), (10, 0), vg, PlannerSpec("astar"))
    # moves 1-5 depart at 0, 1333.3, …, 5333.3 s, before T = 6665.7 s; moves 6-10 at 6666.7 s and later, after
    expected = 5 * cell / (vg + c) + 5 * cell / (vg - c)
    assert path.graph_time_s == pytest.approx(expected, rel=1e-12)
    later = plan_path(grid, (0, 0), (10, 0), vg, PlannerSpec("astar"), depart_s=reverse + 10.0)
    assert later.graph_time_s == pytest.approx(10 * cell / (vg - c), rel=1e-12)


def test_plan_reads_a_grid_file_over_time_and_sweeps_departures(tmp_path):
    rng = np.random.default_rng(9)
    u, v, depth = moving_jet(rng, 14, 18, 5)
    times = np.arange(5) * 6 * 3600.0
    path = write_series_file(tmp_path / "tv.nc", u, v, depth, times)
    water = np.argwhere(depth > 0)
    start, goal = tuple(int(c) for c in water[0][::-1]), tuple(int(c) for c in water[-1][::-1])
    out = tmp_path / "p"
    result = invoke("plan", "--grid", path, "--time-varying", "--start-cell", f"{start[0]},{start[1]}",
                    "--goal-cell", f"{goal[0]},{goal[1]}", "--speed", str(SPEED), "--depart-window",
                    "2020-01-01T00:00:00Z/2020-01-01T12:00:00Z", "--depart-step", "3h", "--out", out,
                    "--formats", "json", "--neighbours", "8", "--refine", "off")
    assert result.returncode == 0, result.stderr
    doc = json.loads((out / "plan.json").read_text())
    table = doc["departures"]
    assert [d["depart_utc"][:13] for d in table] == ["2020-01-01T00", "2020-01-01T03", "2020-01-01T06",
                                                     "2020-01-01T09", "2020-01-01T12"]
    for i, d in enumerate(table):
        want = earliest_arrival(packed(u.astype(np.float32)), packed(v.astype(np.float32)), depth, times, start,
                                goal, i * 3 * 3600.0, 8)
        assert d["travel_time_s"] == pytest.approx(want, rel=1e-9)
    best = min(range(len(table)), key=lambda i: i * 3 * 3600.0 + table[i]["travel_time_s"])
    assert doc["start_time"] == table[best]["depart_utc"]
    assert doc["travel_time_s"] == pytest.approx(table[best]["travel_time_s"], rel=1e-12)
    assert doc["currents"]["time_varying"] and doc["currents"]["snapshots"] == 5
    assert "departure 2020-01-01T03" in result.stdout


def test_a_static_file_gives_exactly_the_static_plan(tmp_path):
    rng = np.random.default_rng(2)
    u, v, depth = random_field(rng, 20, 30, 1.5, SPEED, 0.05)
    depth[2, 2] = depth[17, 27] = 500.0
    from conftest import write_grid_nc

    grid = write_grid_nc(tmp_path / "g.nc", u, v, depth)
    docs = []
    for extra in ([], ["--time-varying"]):
        out = tmp_path / f"o{len(extra)}"
        result = invoke("plan", "--grid", grid, "--start-cell", "2,2", "--goal-cell", "27,17", "--speed", str(SPEED),
                        *extra, "--out", out, "--formats", "json")
        assert result.returncode == 0, result.stderr
        docs.append(json.loads((out / "plan.json").read_text()))
    assert docs[0]["travel_time_s"] == docs[1]["travel_time_s"]
    assert docs[0]["waypoints"] == docs[1]["waypoints"]


def test_the_neural_grid_refuses_changing_currents(tmp_path):
    rng = np.random.default_rng(9)
    u, v, depth = moving_jet(rng, 10, 12, 3)
    path = write_series_file(tmp_path / "tv.nc", u, v, depth, [0.0, 3600.0, 7200.0])
    water = np.argwhere(depth > 0)
    result = invoke("plan", "--grid", path, "--time-varying", "--algorithm", "neural", "--start-cell",
                    f"{water[0][1]},{water[0][0]}", "--goal-cell", f"{water[-1][1]},{water[-1][0]}",
                    "--out", tmp_path / "o")
    assert result.returncode == 2 and "static model" in result.stderr and not (tmp_path / "o").exists()


def test_demo_dates_as_one_forecast_planned_and_flown(tmp_path):
    """The demo's two OSCAR days as one time-varying forecast: a plan through it, flown by the simulator in the
    same field, and the recordings showing both snapshots along mission_time."""
    import glidermission

    data = glidermission.__file__.replace("__init__.py", "missions/data")
    env = ["--currents", f"{data}/oscar_currents_final_2016*.nc", "--bathymetry",
           f"{data}/etopo5_taiwan.cdf", "--bbox", "121,21,124.8,25.6", "--start", "21.5,122.8",
           "--goal", "24.1,123.3"]
    static = run_cli("plan", *env, "--out", tmp_path / "static", "--formats", "json")
    moving = run_cli("plan", *env, "--time-varying", "--out", tmp_path / "tv", "--formats", "json,mcap,rrd")
    assert static.returncode == 0 and moving.returncode == 0, static.stderr + moving.stderr
    a = json.loads((tmp_path / "static" / "plan.json").read_text())
    b = json.loads((tmp_path / "tv" / "plan.json").read_text())
    assert b["currents"]["snapshots"] == 2 and b["travel_time_s"] != a["travel_time_s"]
    from mcap.reader import make_reader

    with open(tmp_path / "tv" / "plan.mcap", "rb") as f:
        stamps = [m.log_time for _, c, m in make_reader(f).iter_messages() if c.topic == "/environment/currents"]
    assert len(stamps) == 2 and stamps[1] - stamps[0] == 10 * 86400 * 10**9
    from rerun.chunk import RrdReader

    shown = []  # in plan.rrd each snapshot stands at its time on mission_time and at its glide cycle on cycle
    for chunk in RrdReader(str(tmp_path / "tv" / "plan.rrd")).stream().filter(content="/map/sea/speed"):
        if not chunk.is_static:
            shown += [(row["mission_time"], row["cycle"]) for row in chunk.to_record_batch().to_pylist()]
    surfacings = [w["eta_s"] for w in b["waypoints"][1:]]
    assert [(t.total_seconds(), c) for t, c in sorted(shown)] == [
        (0.0, 0), (10 * 86400.0, sum(eta <= 10 * 86400.0 for eta in surfacings))]
    flown = run_cli("simulate", tmp_path / "tv", "--out", tmp_path / "sim")
    assert flown.returncode == 0, flown.stderr
    sim = json.loads((tmp_path / "sim" / "sim.json").read_text())
    assert sim["arrived"] and abs(sim["duration_s"] / b["travel_time_s"] - 1.0) < 0.03


@pytest.mark.parametrize("when, interp, expected", [("2016-01-27T12:00:00Z", "linear", 0.25),
                                                    ("2016-01-27T14:00:00Z", "nearest", 0.3),
                                                    ("2016-01-26T00:00:00Z", "linear", 0.1)])
def test_a_pattern_of_daily_files_honours_time_and_interpolation_as_one_file_does(tmp_path, when, interp, expected):
    """Three daily OSCAR files of 0.1, 0.2 and 0.3 m/s east: --time and --time-interp pick from and between them,
    read back from the grid file with xarray."""
    import xarray as xr
    from layouts import oscar_v2

    import glidermission

    lat, lon = np.arange(20.0, 24.01, 0.25), np.arange(121.0, 125.01, 0.25)
    for k in range(3):
        oscar_v2(tmp_path / f"oscar_currents_final_201601{26 + k}.nc",
                 lambda la, lo, k=k: (np.full(la.shape, 0.1 * (k + 1)), np.zeros(la.shape)), day=9521.0 + k,
                 lat=lat, lon=lon)
    etopo = glidermission.__file__.replace("__init__.py", "missions/data/etopo5_taiwan.cdf")
    ran = invoke("grid", "--currents", tmp_path / "oscar_currents_final_2016*.nc", "--bathymetry", etopo, "--bbox",
                 "122.5,21.5,123.5,22.5", "--cell-size", "5000", "--time", when, "--time-interp", interp, "--out",
                 tmp_path / "g.nc")
    assert ran.returncode == 0, ran.stderr
    with xr.open_dataset(tmp_path / "g.nc") as g:
        u = g["u"].values[g["depth"].values > 0]
    assert u == pytest.approx(expected, abs=1e-5)  # east rotated onto the projection's axes: a few µm/s


def test_a_time_outside_a_pattern_of_files_is_refused(tmp_path):
    from layouts import oscar_v2

    import glidermission

    lat, lon = np.arange(20.0, 24.01, 0.25), np.arange(121.0, 125.01, 0.25)
    for k in range(2):
        oscar_v2(tmp_path / f"oscar_currents_final_201601{26 + k}.nc",
                 lambda la, lo: (np.full(la.shape, 0.1), np.zeros(la.shape)), day=9521.0 + k, lat=lat, lon=lon)
    etopo = glidermission.__file__.replace("__init__.py", "missions/data/etopo5_taiwan.cdf")
    ran = invoke("grid", "--currents", tmp_path / "oscar_currents_final_2016*.nc", "--bathymetry", etopo, "--bbox",
                 "122.5,21.5,123.5,22.5", "--cell-size", "5000", "--time", "2017-01-01", "--out", tmp_path / "g.nc")
    lines = reported(ran.stderr)
    assert ran.returncode == 2 and len(lines) == 1 and "is outside" in lines[0] and not (tmp_path / "g.nc").exists()


def test_the_vehicle_flies_a_grid_with_a_time_axis_as_it_changes(tmp_path):
    import glidermission
    from glidermission.usecases.flying import glider_request

    data = glidermission.__file__.replace("__init__.py", "missions/data")
    ran = run_cli("grid", "--currents", f"{data}/oscar_currents_final_2016*.nc", "--bathymetry",
                  f"{data}/etopo5_taiwan.cdf", "--bbox", "121,21,124.8,25.6", "--cell-size", "4000", "--time-varying",
                  "--out", tmp_path / "series.nc")
    assert ran.returncode == 0, ran.stderr
    given = {("environment", "grid"): tmp_path / "series.nc", ("glider", "listen"): "udpin:127.0.0.1:9"}
    assert len(glider_request(given).world.series) == 2
    assert glider_request({**given, ("environment", "time_varying"): False}).world.series is None  # --one-snapshot


def test_the_heuristic_bounds_the_ground_speed_of_every_blend_between_snapshots():
    """A cross current that swings from north to south: at each snapshot the vehicle makes good 0.44·Vg east, half
    way between them (no current) the whole Vg. The A* bound must hold for the blends the planner flies."""
    from glidermission.plan.heuristic import best_speeds
    from glidermission.plan.moves import neighbourhood

    rng = np.random.default_rng(3)
    cross = 0.9 * SPEED
    u = np.stack([rng.uniform(-0.05, 0.05, (6, 6)), rng.uniform(-0.05, 0.05, (6, 6))])
    v = np.stack([np.full((6, 6), cross), np.full((6, 6), -cross)])
    grid = series_grid(u, v, np.full((6, 6), 500.0), [0.0, 3600.0])
    moves = neighbourhood(32)
    bound = best_speeds(grid, moves, SPEED)
    uc, vc = packed(u), packed(v)
    for w in np.linspace(0.0, 1.0, 201):
        bu, bv = (1 - w) * uc[0] + w * uc[1], (1 - w) * vc[0] + w * vc[1]
        for k in range(moves.count):
            speed = oracle._speed(bu, bv, moves.ex[k], moves.ey[k], SPEED)
            assert np.all(~np.isfinite(speed) | (speed <= bound[k] * (1 + 1e-12))), (w, k)
    east = moves.index(1, 0)
    assert bound[east] >= SPEED  # the still water half way, not the 0.44·Vg of either snapshot


def test_the_heuristic_bound_is_the_greatest_speed_over_every_cell_and_blend():
    """The kernel passes over the cells it knows cannot raise a best; what it finds must still be the greatest of
    max(a·e, b·e) + √(Vg² − p²) (heuristic.py) over every water cell and snapshot pair, computed here over all of
    them at once: a jet at 1.6·Vg across eddies and still water, 300 rows (the kernel's table of currents that
    cannot raise a best is made again after 256), four pairs."""
    from glidermission.plan.heuristic import best_speeds
    from glidermission.plan.moves import neighbourhood

    rng = np.random.default_rng(12)
    ny, nx, n = 300, 90, 5
    yy = np.arange(ny)[None, :, None]
    jet = 1.6 * SPEED * np.exp(-(((yy - 150 - 20 * np.arange(n)[:, None, None]) / 25.0) ** 2))
    u = jet + rng.normal(0.0, 0.1, (n, ny, nx))
    v = rng.normal(0.0, 0.1, (n, ny, nx)) * np.linspace(0.2, 1.0, nx)
    depth = np.where(rng.random((ny, nx)) < 0.1, -5.0, 300.0)
    grid = series_grid(u, v, depth, np.arange(n) * 3600.0)
    for neighbours in (8, 32):
        moves = neighbourhood(neighbours)
        bound = best_speeds(grid, moves, SPEED)
        water = depth > 0.0
        counts_u, counts_v = np.round(u / STEP).astype(np.int16), np.round(v / STEP).astype(np.int16)
        want = np.zeros(moves.count)
        for t in range(n - 1):
            au, av = (c[t][water] * STEP for c in (counts_u, counts_v))
            bu, bv = (c[t + 1][water] * STEP for c in (counts_u, counts_v))
            for k, (ex, ey) in enumerate(zip(moves.ex, moves.ey)):
                along = np.maximum(au * ex + av * ey, bu * ex + bv * ey)
                pa, pb = au * -ey + av * ex, bu * -ey + bv * ex
                p = np.where(pa * pb <= 0.0, 0.0, np.minimum(np.abs(pa), np.abs(pb)))
                speed = np.where(p <= SPEED, along + np.sqrt(np.maximum(SPEED * SPEED - p * p, 0.0)), -np.inf)
                want[k] = max(want[k], speed.max())
        np.testing.assert_allclose(bound, want, rtol=1e-14, atol=0.0)


def test_the_fifo_check_counts_each_failing_move_once():
    """A following current that strengthens from 0 to 0.25 m/s within 10 minutes: an eastward move departing later
    arrives sooner at every time checked, westward ones never. Each failing move is counted once."""
    shape = (6, 8)
    u = np.array([np.zeros(shape), np.full(shape, 0.25), np.full(shape, 0.25)])
    grid = series_grid(u, np.zeros_like(u), np.full(shape, 100.0), [0.0, 600.0, 7200.0])
    path = plan_path(grid, (0, 2), (7, 2), SPEED, PlannerSpec("astar"))
    fifo = path.fifo
    assert fifo.times_checked > 3
    assert 0 < fifo.violations <= fifo.moves_checked
    # the moves checked: every move out of the path's cells and out of every cell (a grid this small is sampled whole)
    origins = [tuple(c) for c in path.cells] + [(x, y) for y in range(shape[0]) for x in range(shape[1])]
    assert fifo.moves_checked == 8 * len(origins)
    eastward = sum(1 for x, y in origins for dy in (-1, 0, 1) if x + 1 < shape[1] and 0 <= y + dy < shape[0])
    assert fifo.violations == eastward  # each eastward move once; none across or against the current
