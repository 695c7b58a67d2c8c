"""Re-planning at the surface as forecasts arrive: a stale plan flown through currents it did not know."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import invoke, reported, run_cli
from forecasts import SPEED, START, sea, wall, write_forecast

from glidermission.ocean import write_grid
from glidermission.ocean.gridmap import GridMap


@pytest.fixture(scope="module")
def stale(tmp_path_factory):
    base = tmp_path_factory.mktemp("replan")
    grid = sea()
    write_grid(grid, base / "still.nc")  # the forecast the plan was made on: still water
    truth = wall(grid)
    calm = np.zeros(grid.shape)
    write_forecast(base / "truth.nc", grid, [truth, truth], [calm, calm], [0.0, 96.0], None)
    write_forecast(base / "f6h.nc", grid, [truth, truth], [calm, calm], [6.0, 96.0], "2020-01-01T06:00:00Z")
    result = run_cli("plan", "--grid", base / "still.nc", "--start-cell", "2,8", "--goal-cell", "37,8", "--speed",
                     str(SPEED), "--start-time", START, "--out", base / "plan", "--formats", "json,waypoints")
    assert result.returncode == 0, result.stderr
    return base


def test_a_stale_route_into_a_wall_of_current_is_re_planned_around_it(stale, tmp_path):
    closed = run_cli("simulate", stale / "plan", "--truth-currents", stale / "truth.nc", "--out", tmp_path / "c")
    again = run_cli("simulate", stale / "plan", "--truth-currents", stale / "truth.nc", "--replan", "--forecast",
                    stale / "f6h.nc", "--out", tmp_path / "r")
    a = json.loads((tmp_path / "c" / "sim.json").read_text())
    b = json.loads((tmp_path / "r" / "sim.json").read_text())
    assert closed.returncode == (0 if a["arrived"] else 1) and again.returncode == 0, closed.stderr + again.stderr
    print(f"into a wall of current: closed loop {'arrived' if a['arrived'] else 'did not arrive'} after "
          f"{a['duration_s'] / 3600:.1f} h; re-planning arrived after {b['duration_s'] / 3600:.1f} h")
    assert b["arrived"]
    assert not a["arrived"] or b["duration_s"] < 0.8 * a["duration_s"]
    used = [r for r in b["replans"] if r["forecast"] == "f6h.nc"]
    assert used and all(r["t_s"] >= 6 * 3600 for r in used)  # never before it was issued
    assert all(r["forecast"] == "plan" for r in b["replans"] if r["t_s"] < 6 * 3600)
    # the route it flew went around: north of the wall, where the water is calm
    assert max(b["track"]["y_m"]) > sea().y[17] + 500.0
    assert "re-planned" in again.stdout


def test_a_forecast_issued_after_the_run_is_said_to_be_unused(stale, tmp_path):
    """--replan with a forecast issued only after the arrival: no re-plan is made, and the run says so."""
    grid = sea()
    calm = np.zeros(grid.shape)
    late = write_forecast(tmp_path / "late.nc", grid, [wall(grid)] * 2, [calm, calm], [2000.0, 2100.0],
                          "2020-03-25T08:00:00Z")  # 2000 h after the start
    result = run_cli("simulate", stale / "plan", "--replan", "--forecast", late, "--out", tmp_path / "r")
    sim = json.loads((tmp_path / "r" / "sim.json").read_text())
    assert result.returncode == 0 and sim["arrived"] and sim["duration_s"] < 2000 * 3600, result.stderr
    assert sim["replans"] == []
    said = [line.strip() for line in result.stdout.splitlines() if "re-plan" in line]
    assert said == ["no re-plan: none of the --forecast files was issued by the last surfacing; the plan was flown "
                    "closed loop"]


def test_the_recordings_show_the_re_planned_routes(stale, tmp_path):
    from mcap.reader import make_reader

    result = run_cli("simulate", stale / "plan", "--truth-currents", stale / "truth.nc", "--replan", "--forecast",
                     stale / "f6h.nc", "--replan-every", "12h", "--out", tmp_path / "r")
    assert result.returncode == 0, result.stderr
    sim = json.loads((tmp_path / "r" / "sim.json").read_text())
    made = [r for r in sim["replans"] if r["waypoints"]]
    gaps = np.diff([r["t_s"] for r in sim["replans"]])
    assert made and np.all(gaps >= 12 * 3600 - 1e-6)
    with open(tmp_path / "r" / "sim.mcap", "rb") as f:
        routes = [(m.log_time, json.loads(m.data)) for _, c, m in make_reader(f).iter_messages()
                  if c.topic == "/sim/replans"]
    assert len(routes) == len(made)
    start_ns = 1577836800 * 10**9
    assert [t - start_ns for t, _ in routes] == [round(r["t_s"] * 1e9) for r in made]
    from rerun.chunk import RrdReader

    drawn = []  # in sim.rrd each route stands at its time, and at the glide cycle it was made in
    for chunk in RrdReader(str(tmp_path / "r" / "sim.rrd")).stream().filter(content="/map/replanned"):
        drawn += [(row["mission_time"].total_seconds(), row["cycle"]) for row in chunk.to_record_batch().to_pylist()]
    fixes = [f["t_s"] for f in sim["surfacings"][1:]]
    assert sorted(drawn) == [(pytest.approx(r["t_s"], abs=1e-6), sum(t <= r["t_s"] for t in fixes)) for r in made]


def moving(grid: GridMap, hours: list[float]) -> tuple[list, list]:
    """An eastward jet of 1.2·Vg whose axis moves north 1 km an hour; the snapshots at `hours`."""
    rows = np.arange(grid.rows)[:, None] * np.ones((1, grid.cols))
    us = [1.2 * SPEED * np.exp(-((rows - (4 + h)) / 2.0) ** 2) for h in hours]
    return us, [np.zeros(grid.shape)] * len(hours)


def test_a_plan_on_a_stale_snapshot_through_a_moving_jet_with_two_later_forecasts(tmp_path):
    grid = sea()
    hours = [float(h) for h in range(0, 97, 6)]
    us, vs = moving(grid, hours)
    write_forecast(tmp_path / "truth.nc", grid, us, vs, hours, None)
    stale_u, _ = moving(grid, [0.0])  # the jet as it was at the start, frozen
    from dataclasses import replace

    write_grid(replace(grid, u=stale_u[0]), tmp_path / "stale.nc")
    for name, issued in (("f12h.nc", 12.0), ("f36h.nc", 36.0)):
        later = [h for h in hours if h >= issued]
        fu, fv = moving(grid, later)
        write_forecast(tmp_path / name, grid, fu, fv, later, f"2020-01-{1 + int(issued // 24):02d}T"
                                                            f"{int(issued % 24):02d}:00:00Z")
    assert run_cli("plan", "--grid", tmp_path / "stale.nc", "--start-cell", "2,4", "--goal-cell", "37,20", "--speed",
                   str(SPEED), "--start-time", START, "--out", tmp_path / "p", "--formats", "json").returncode == 0
    runs = {}
    for name, extra in (("closed", []), ("replan", ["--replan", "--forecast", tmp_path / "f12h.nc", "--forecast",
                                                    tmp_path / "f36h.nc"])):
        result = run_cli("simulate", tmp_path / "p", "--truth-currents", tmp_path / "truth.nc", *extra, "--out",
                         tmp_path / name)
        assert result.returncode == 0, result.stderr
        runs[name] = json.loads((tmp_path / name / "sim.json").read_text())
    a, b = runs["closed"], runs["replan"]
    print(f"moving jet: closed loop {a['duration_s'] / 3600:.1f} h ({'arrived' if a['arrived'] else 'not arrived'}), "
          f"re-planning {b['duration_s'] / 3600:.1f} h")
    assert b["arrived"]
    assert not a["arrived"] or b["duration_s"] <= a["duration_s"]
    issued = {"plan": 0.0, "f12h.nc": 12 * 3600.0, "f36h.nc": 36 * 3600.0}
    assert all(r["t_s"] >= issued[r["forecast"]] for r in b["replans"])
    assert {r["forecast"] for r in b["replans"]} >= {"f12h.nc"}


def test_a_forecast_that_does_not_cover_the_box_or_the_time_is_refused(stale, tmp_path):
    import layouts

    elsewhere = layouts.oscar_v2(tmp_path / "far.nc", lambda la, lo: (0.1 + 0 * la, 0 * la),
                                 lat=np.arange(-10, -5.01, 0.25), lon=np.arange(10, 15.01, 0.25))
    result = run_cli("simulate", stale / "plan", "--replan", "--forecast", elsewhere, "--out", tmp_path / "o")
    assert result.returncode == 2 and "far.nc" in result.stderr and len(reported(result.stderr)) == 1
    assert not (tmp_path / "o").exists()
    grid = sea()
    old = write_forecast(tmp_path / "old.nc", grid, [np.zeros(grid.shape)] * 2, [np.zeros(grid.shape)] * 2,
                         [-48.0, -24.0], "2019-12-30T00:00:00Z")
    result = run_cli("simulate", stale / "plan", "--replan", "--forecast", old, "--out", tmp_path / "o")
    assert result.returncode == 2 and "old.nc" in result.stderr and "before the mission starts" in result.stderr
    assert not (tmp_path / "o").exists()
    from dataclasses import replace

    for name, other in (("shifted", replace(grid, x=grid.x + 50_000.0)),  # the same size of grid, 50 km east
                        ("reprojected", replace(grid, crs="+proj=aeqd +lat_0=10 +lon_0=100 +units=m"))):
        path = write_forecast(tmp_path / f"{name}.nc", other, [np.zeros(grid.shape)] * 2,
                              [np.zeros(grid.shape)] * 2, [6.0, 96.0], "2020-01-01T06:00:00Z")
        result = invoke("simulate", stale / "plan", "--replan", "--forecast", path, "--out", tmp_path / "o")
        lines = reported(result.stderr)
        assert result.returncode == 2 and len(lines) == 1 and "another sea" in lines[0], result.stderr
        assert not (tmp_path / "o").exists()


def bad_forecasts(folder, grid: GridMap) -> dict[str, str]:
    """Files a forecast folder at sea receives, none of which a station can use: each name and what is wrong."""
    import os

    calm = [np.zeros(grid.shape)] * 2
    (folder / "corrupt.nc").write_bytes(b"CDF\x01" + np.random.default_rng(1).bytes(4096))
    write_forecast(folder / "absurd.nc", grid, [np.full(grid.shape, 1e30)] * 2, calm, [8.0, 96.0],
                   "2020-01-01T08:00:00Z")
    small = sea(rows=12, cols=20)
    write_forecast(folder / "other-shape.nc", small, [np.zeros(small.shape)] * 2, [np.zeros(small.shape)] * 2,
                   [8.0, 96.0], "2020-01-01T08:00:00Z")
    os.symlink("/dev/zero", folder / "zero.nc")
    os.mkfifo(folder / "pipe.nc")
    with open(folder / "sparse.nc", "wb") as f:
        f.truncate(10 * 2**30)
    (folder / ".copying.nc").write_bytes(b"CDF\x01")
    settled = os.stat(folder).st_mtime - 60
    for name in ("corrupt.nc", "absurd.nc", "other-shape.nc", "sparse.nc"):
        os.utime(folder / name, (settled, settled))
    return {"corrupt.nc": "", "absurd.nc": "", "other-shape.nc": "", "zero.nc": "not a regular file",
            "pipe.nc": "not a regular file", "sparse.nc": ""}


def test_a_forecast_folder_skips_what_it_cannot_use_and_waits_for_what_is_still_arriving(stale, tmp_path):
    """No file in the folder ends the mission: each bad one is skipped once with its reason, a file still being
    written is read once it has settled, and one rewritten in place is read again."""
    import os
    import shutil

    from glidermission.export.plan_json import read_plan_package
    from glidermission.usecases.forecasts import SETTLE_S, ForecastFolder

    folder = tmp_path / "forecasts"
    folder.mkdir()
    bad = bad_forecasts(folder, sea())
    data = (stale / "f6h.nc").read_bytes()
    (folder / "a-late.nc").write_bytes(data[: len(data) // 2])  # being copied in (first in the folder's order)
    said: list[str] = []
    watch = ForecastFolder(read_plan_package(stale / "plan"), folder, said.append)
    assert [f.name for f in watch.forecasts] == ["plan"]
    for name, why in bad.items():
        lines = [line for line in said if f"forecast {name} skipped" in line]
        assert len(lines) == 1 and why in lines[0], (name, said)
    assert [line for line in said if "a-late.nc" in line] == ["  forecast a-late.nc: still arriving; read at a later "
                                                            "surfacing"]
    assert not any("copying" in line for line in said)  # hidden: renamed when whole
    before = len(said)
    with open(folder / "a-late.nc", "ab") as f:  # the copy goes on
        f.write(data[len(data) // 2: len(data) // 2 + 4096])
    watch.scan()
    assert len(said) == before  # nothing new to say: each file is judged once until it changes
    (folder / "a-late.nc").write_bytes(data)
    past = os.stat(folder / "a-late.nc").st_mtime - 2 * SETTLE_S
    os.utime(folder / "a-late.nc", (past, past))
    assert [f.name for f in watch.scan()] == ["plan", "a-late.nc"]
    assert watch.forecasts[1].issued.isoformat().startswith("2020-01-01T06:00")
    shutil.copy(stale / "truth.nc", folder / "corrupt.nc")  # the bad file replaced by a good one
    os.utime(folder / "corrupt.nc", (past, past))
    assert [f.name for f in watch.scan()] == ["plan", "a-late.nc", "corrupt.nc"]


@pytest.mark.parametrize("signed", [False, True])
def test_the_ground_station_re_plans_a_flying_vehicle_over_mavlink(stale, tmp_path, signed):
    """The simulated vehicle flies in the wall's currents; the station, at each surfacing fix, re-plans with the
    newest forecast in a folder and uploads the new mission while the vehicle waits at the surface."""
    import shutil
    import subprocess
    import sys

    import linkkit

    folder = tmp_path / "forecasts"
    folder.mkdir()
    shutil.copy(stale / "f6h.nc", folder)
    bad = {} if signed else bad_forecasts(folder, sea())  # the mission flies on through a folder of bad files
    key = ["--signing-passphrase", "wall"] if signed else []
    port = linkkit.free_port()
    log = tmp_path / "vehicle.mcap"
    proc = subprocess.Popen([sys.executable, "-m", "glidermission", "vehicle", "--grid", str(stale / "truth.nc"),
                             "--speed", str(SPEED), "--listen", f"udpin:127.0.0.1:{port}", "--speedup", "40000",
                             "--surface-wait", "0.4", "--log", str(log), *key], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert "simulated glider" in proc.stdout.readline()
        result = run_cli("upload", stale / "plan", "--to", f"udpout:127.0.0.1:{port}", "--monitor", "--replan",
                         "--forecast-dir", folder, "--record", tmp_path / "telemetry.mcap", *key, timeout=240)
    finally:
        proc.terminate()
        proc.communicate(timeout=20)
    assert result.returncode == 0, result.stderr
    assert "mission complete" in result.stdout
    lines = [line for line in result.stdout.splitlines() if line.strip().startswith("re-planned with f6h.nc")]
    assert len(lines) == 1  # one newer forecast: one re-plan, at the first surfacing after it was issued
    hours = float(lines[0].split(" at ")[1].split(" h")[0])
    assert hours >= 6.0
    from mcap.reader import make_reader

    with open(log, "rb") as f:
        said = [json.loads(m.data)["message"] for _, c, m in make_reader(f).iter_messages()
                if c.topic == "/vehicle/status"]
    assert any(text.startswith("new mission of") for text in said)
    assert not any("stopped" in text for text in said)
    surfacings = [text for text in said if text.startswith("surfacing ")]  # the vehicle's own log of them
    printed = [line for line in result.stdout.splitlines() if "] vehicle: surfacing " in line]
    assert len(printed) == len(surfacings) > 3  # every one printed, through the re-plan's upload too
    done, total = result.stdout.split("] vehicle: mission complete")[0].rsplit("[", 1)[1].split("/")
    assert done == total and int(total) == len(surfacings)  # the count follows the re-plan to the end
    with open(tmp_path / "telemetry.mcap", "rb") as f:
        recorded = [json.loads(m.data)["message"] for _, c, m in make_reader(f).iter_messages()
                    if c.topic.endswith("status")]
    assert sum(text.startswith("surfacing ") for text in recorded) == len(surfacings)
    with open(tmp_path / "telemetry.mcap", "rb") as f:
        station = [json.loads(m.data)["message"] for _, c, m in make_reader(f).iter_messages()
                   if c.topic == "/station/log"]
    for name in bad:
        assert sum(f"forecast {name} skipped" in line for line in result.stdout.splitlines()) == 1, name
        assert sum(f"forecast {name} skipped" in line for line in station) == 1, name
    assert any(line.startswith("re-planned with f6h.nc") for line in station)
