"""The surfacing schedule: yos underwater between surfacings, and the time spent at the surface.

Checked against the glide written out here (a yo from top a to dive h and up to top b covers (h − (a + b)/2)/γ
through the water at Vg), an analytic uniform current (the drift at the surface is c × the surface time), the
MAVLink file read by pymavlink's mavwp, the Slocum files by a parser of the format, KML through fastkml, and the
shelf mission over real bathymetry (NOAA ETOPO5) read back with xarray.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from conftest import invoke, reported, run_cli, write_grid_nc
from slocum_files import mafile, numbered

SHELF = Path(__file__).parents[1] / "src" / "glidermission" / "missions" / "shelf.toml"
HOUR = 3600.0
SURFACING_KINDS = {"start", "surfacing", "turn", "goal"}


def tops(doc) -> np.ndarray:
    return np.array([w["depth_m"] for w in doc["waypoints"]])


def cycle_seconds_from_the_glide(doc) -> np.ndarray:
    """The water frame, as written here: a cycle of dive h between tops a and b lasts (h − (a + b)/2)/(γ·Vg)."""
    v = doc["vehicle"]
    dive = np.array([w["dive_depth_m"] for w in doc["waypoints"]])[:-1]
    top = tops(doc)
    return (dive - (top[:-1] + top[1:]) / 2) / (v["glide_ratio"] * v["speed_mps"])


def cycle_seconds_planned(doc) -> np.ndarray:
    eta = np.array([w["eta_s"] for w in doc["waypoints"]])
    dwell = np.array([w["surface_time_s"] for w in doc["waypoints"]])
    return np.diff(eta) - dwell[:-1]


@pytest.fixture(scope="module")
def shelf(tmp_path_factory):
    base = tmp_path_factory.mktemp("shelf")
    plans = {}
    for name, extra in (("paper", []), ("slocum", ["--surface-interval", "4h", "--surface-time", "15m"])):
        out = base / name
        result = invoke("plan", SHELF, "--out", out, "--formats", "json,waypoints,slocum,kml", *extra)
        assert result.returncode == 0, result.stderr
        plans[name] = (out, json.loads((out / "plan.json").read_text()), result.stdout)
    return plans


def test_the_paper_rule_surfaces_after_every_cycle(shelf):
    out, doc, _ = shelf["paper"]
    s = doc["summary"]
    assert {w["kind"] for w in doc["waypoints"]} <= SURFACING_KINDS and not tops(doc).any()
    assert s["surfacings"] == s["cycles"] - 1 and s["yos"] == 0 and s["surface_time_s"] == 0.0
    assert cycle_seconds_planned(doc) == pytest.approx(cycle_seconds_from_the_glide(doc), abs=1e-6)
    assert not list(out.glob("surfac*.ma"))
    assert all(mafile(p)[1]["num_half_cycles_to_do"] == -1 for p in numbered(out, "yo"))


def test_on_the_shelf_a_slocum_surfaces_every_four_hours_and_yos_between(shelf):
    _, paper, _ = shelf["paper"]
    out, doc, said = shelf["slocum"]
    s, w = doc["summary"], doc["waypoints"]
    kinds = [x["kind"] for x in w]
    up = [k for k, kind in enumerate(kinds) if kind in SURFACING_KINDS]
    eta = np.array([x["eta_s"] for x in w])
    dwell = np.array([x["surface_time_s"] for x in w])
    print(f"shelf, {paper['summary']['cycles']} cycles: the paper's rule surfaces {paper['summary']['surfacings']} "
          f"times in {paper['summary']['travel_time_s'] / HOUR:.1f} h; every 4 h with 15 min up: {s['surfacings']} "
          f"surfacings, {s['yos']} yos, {s['travel_time_s'] / HOUR:.1f} h")
    assert s["surfacings"] == len(up) - 2 and s["surfacings"] <= s["travel_time_s"] / (4 * HOUR)
    assert s["yos"] > 5 * s["surfacings"] and s["yos"] == kinds.count("yo") + kinds.count("underwater_turn")
    assert s["surface_time_s"] == pytest.approx(900.0 * s["surfacings"]) == dwell.sum()
    assert dwell[up[1:-1]] == pytest.approx(900.0) and not dwell[[k for k in range(len(w)) if k not in up]].any()
    for i, j in zip(up[:-2], up[1:-1]):  # surfaced at the first cycle's end 4 h after diving, not before
        left = eta[i] + dwell[i]
        assert eta[j] - left >= 4 * HOUR - 1e-6
        assert j == i + 1 or eta[j - 1] - left < 4 * HOUR
    assert set(tops(doc)[[k for k in range(len(w)) if k not in up]]) == {5.0}
    assert cycle_seconds_planned(doc) == pytest.approx(cycle_seconds_from_the_glide(doc), abs=1e-6)
    assert s["travel_time_s"] == pytest.approx(eta[-1]) and eta[-1] > paper["summary"]["travel_time_s"]
    assert f"surfaces {s['surfacings']} times on the way" in said

    grid = xr.open_dataset(out / "grid.nc")  # no dive reaches within the clearance of the seabed under it
    x, y = np.asarray(grid["x"]), np.asarray(grid["y"])
    apex = doc["apexes"]
    cx = np.abs(np.asarray(apex["x_m"])[:, None] - x[None]).argmin(1)
    cy = np.abs(np.asarray(apex["y_m"])[:, None] - y[None]).argmin(1)
    dive = np.array([x["dive_depth_m"] for x in w])[:-1]
    assert (np.asarray(grid["depth"])[cy, cx] - doc["vehicle"]["bottom_clearance_m"] - dive >= -1e-6).all()


def test_the_schedule_in_the_mavlink_file(shelf):
    from pymavlink import mavutil, mavwp

    out, doc, _ = shelf["slocum"]
    loader = mavwp.MAVWPLoader()
    loader.load(str(out / "mission.waypoints"))
    items = [loader.wp(i) for i in range(loader.count())]
    w = doc["waypoints"]
    cmd = mavutil.mavlink
    loiters = [k for k, it in enumerate(items) if it.command == cmd.MAV_CMD_NAV_LOITER_TIME]
    ends = [it for k, it in enumerate(items[2:], start=2)
            if it.command == cmd.MAV_CMD_NAV_WAYPOINT and (k - 2 - sum(lk < k for lk in loiters)) % 2 == 1]
    assert len(ends) == len(w) - 1 == doc["summary"]["cycles"]
    assert [e.z for e in ends] == pytest.approx([-x["depth_m"] for x in w[1:]])
    assert sum(e.z == 0 for e in ends) == doc["summary"]["surfacings"] + 1  # and the goal
    assert len(loiters) == doc["summary"]["surfacings"]
    for k in loiters:  # p1 = the seconds at the surface, where the vehicle came up
        it, before = items[k], items[k - 1]
        assert it.param1 == 900.0 and it.z == 0 == before.z and (it.x, it.y) == (before.x, before.y)


def test_the_schedule_in_the_slocum_files_and_the_kml(shelf):
    from fastkml import kml

    out, doc, _ = shelf["slocum"]
    w = doc["waypoints"]
    halves = [mafile(p)[1]["num_half_cycles_to_do"] for p in numbered(out, "yo")]
    assert sum(halves) == 2 * doc["summary"]["cycles"]
    name, args, _ = mafile(out / "surfac10.ma")
    assert name == "surface" and args["when_secs"] == 4 * HOUR and args["keystroke_wait_time"] == 900
    assert args["start_when"] == 9
    assert all(mafile(p)[1]["c_target_depth"] == 5.0 for p in numbered(out, "yo"))
    goto = sum(int(mafile(p)[1]["num_waypoints"]) for p in numbered(out, "goto_l"))
    assert goto == sum(x["kind"] != "yo" for x in w[1:])  # surfacings and turns; the glider yos on between

    document = kml.KML.parse(out / "plan.kml")
    marks = [f for f in document.features[0].features if f.name.split()[0].isdigit()]
    assert len(marks) == len(w)
    assert sum(m.style_url.url == "#underwater" for m in marks) == doc["summary"]["yos"]


@pytest.fixture(scope="module")
def drifting(tmp_path_factory):
    """A uniform eastward current of 0.1 m/s over 200 m of water: 2 h between surfacings, 1 h at the surface."""
    base = tmp_path_factory.mktemp("drift")
    shape = (20, 60)
    write_grid_nc(base / "g.nc", np.full(shape, 0.1), np.zeros(shape), np.full(shape, 200.0))
    result = invoke("plan", "--grid", base / "g.nc", "--start-cell", "2,10", "--goal-cell", "57,10", "--out",
                    base / "plan", "--formats", "json", "--surface-interval", "2h", "--surface-time", "1h",
                    "--max-depth", "150")
    assert result.returncode == 0, result.stderr
    return base, json.loads((base / "plan" / "plan.json").read_text())


def test_at_the_surface_the_vehicle_drifts_with_the_current(drifting):
    base, doc = drifting
    w, t = doc["waypoints"], doc["trajectory"]
    ts, xs, zs = (np.asarray(t[k]) for k in ("t_s", "x_m", "z_m"))
    surfacings = [x for x in w[1:-1] if x["depth_m"] == 0]
    assert surfacings and [x["surface_time_s"] for x in surfacings] == pytest.approx([3600.0] * len(surfacings))
    for x in surfacings:  # the sawtooth holds the drift: at the surface, 0.1 m/s × 3600 s east
        at = (ts >= x["eta_s"] - 1e-6) & (ts <= x["eta_s"] + 3600 + 1e-6)
        assert (zs[at] == 0).all()
        assert xs[at][-1] - xs[at][0] == pytest.approx(360.0, abs=1e-3)

    result = invoke("simulate", base / "plan", "--mode", "open-loop", "--out", base / "open")
    assert result.returncode == 0, result.stdout + result.stderr
    sim = json.loads((base / "open" / "sim.json").read_text())
    assert sim["arrived"] and sim["duration_s"] == pytest.approx(doc["summary"]["travel_time_s"], abs=1.0)


def test_between_surfacings_the_closed_loop_has_no_fix(drifting, tmp_path):
    """In a stronger current than forecast the pilot steers from each surfacing's fix; at a yo's top it has only
    dead reckoning: each command, flown in the forecast (uniform: the displacement is (Vg·sin θ + u, Vg·cos θ)
    × its duration), brings the vehicle from the fix, or underwater from where the last command meant it to be,
    to where the command means it to be."""
    base, doc = drifting
    shape = (20, 60)
    write_grid_nc(tmp_path / "truth.nc", np.full(shape, 0.13), np.full(shape, 0.02), np.full(shape, 200.0))
    result = invoke("simulate", base / "plan", "--truth-currents", tmp_path / "truth.nc", "--out", tmp_path / "s")
    assert result.returncode == 0, result.stdout + result.stderr
    sim = json.loads((tmp_path / "s" / "sim.json").read_text())
    v = doc["vehicle"]
    vg, ratio, climb = v["speed_mps"], v["glide_ratio"], v["climb_depth_m"]
    reckoned, up, off = None, True, []
    for s in sim["surfacings"]:
        c = s["command"]
        if c is None:
            break
        assert s["surfaced"] == up
        start = np.array([s["actual"]["x_m"], s["actual"]["y_m"]]) if up else reckoned
        if not up:
            off.append(float(np.hypot(*(start - [s["actual"]["x_m"], s["actual"]["y_m"]]))))
        seconds = (c["dive_depth_m"] - ((0 if up else climb) + (0 if c["surfaces"] else climb)) / 2) / (ratio * vg)
        theta = math.radians(c["heading_deg"])
        lands = start + seconds * np.array([vg * math.sin(theta) + 0.1, vg * math.cos(theta)])
        meant = np.array(c["expect_xy_m"] or c["target_xy_m"])
        assert np.hypot(*(lands - meant)) < 1.0
        reckoned, up = meant, c["surfaces"]
    assert sim["arrived"] and len(off) > 10 and max(off) > 100.0  # the truth had carried it elsewhere


def test_the_simulated_vehicle_flies_the_schedule_over_mavlink(shelf, tmp_path):
    """Uploaded to the vehicle this project ships, the schedule is flown to the goal: a report per surfacing, none
    at a yo's top (there is no fix underwater)."""
    import linkkit

    out, doc, _ = shelf["slocum"]
    port = linkkit.free_port()
    proc = linkkit.start_vehicle_process(port, "--plan", str(out), "--speedup", "1000000")
    try:
        result = run_cli("upload", out, "--to", f"udpout:127.0.0.1:{port}", "--monitor", "--record",
                         tmp_path / "telemetry.mcap", timeout=240)
    finally:
        console = linkkit.stop(proc)
    assert result.returncode == 0, result.stdout + result.stderr
    up = doc["summary"]["surfacings"] + 1
    assert f"({up} surfacings)" in result.stdout
    assert sum("] surfaced: reached item" in line for line in result.stdout.splitlines()) == up
    assert f"{doc['summary']['cycles']} glide cycles, closed-loop" in console and "mission complete" in console


def test_the_mission_file_says_it_too(shelf, tmp_path):
    _, doc, _ = shelf["slocum"]
    text = SHELF.read_text().replace("min_dive_depth_m = 10.0", 'min_dive_depth_m = 10.0\nsurface_interval = "4h"\n'
                                     'surface_time = "15m"\nclimb_depth_m = 5.0')
    text = text.replace('"data/', f'"{SHELF.parent}/data/')
    (tmp_path / "m.toml").write_text(text)
    result = invoke("plan", tmp_path / "m.toml", "--out", tmp_path / "o", "--formats", "json")
    assert result.returncode == 0, result.stderr
    again = json.loads((tmp_path / "o" / "plan.json").read_text())
    assert again["summary"] == doc["summary"] and again["vehicle"]["surface_interval"] == 4 * HOUR


@pytest.mark.parametrize("options, said", [
    (["--surface-interval", "0"], "--surface-interval"),
    (["--surface-interval", "4h", "--climb-depth", "12"], "--climb-depth 12 m must be zero or more and shallower"),
    (["--surface-time", "-5m"], "--surface-time"),
    (["--surface-time", "3d"], "--surface-time must be 0 to 1 day"),
])
def test_a_schedule_no_glider_can_keep_is_refused_in_one_line(tmp_path, options, said):
    result = invoke("plan", SHELF, "--out", tmp_path / "o", "--formats", "json", *options)
    lines = reported(result.stderr)
    assert result.returncode == 2 and len(lines) == 1 and said in lines[0], result.stderr
    assert not (tmp_path / "o").exists()
