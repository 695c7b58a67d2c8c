"""plan.rrd and sim.rrd read back with rerun's own reader: the layout they open with, and what they hold."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from blueprints import panels, views
from conftest import run_cli, write_grid_nc
from mcap.reader import make_reader
from rerun.chunk import RrdReader
from rk4 import fly

from glidermission.export.plan_json import read_plan_package


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    out = tmp_path_factory.mktemp("rec") / "out"
    assert run_cli("plan", "--out", out).returncode == 0
    ran = run_cli("simulate", out, "--current-noise", "0.05", "--seed", "2")  # a truth other than the forecast
    assert ran.returncode in (0, 1), ran.stderr
    return out, json.loads((out / "plan.json").read_text()), json.loads((out / "sim.json").read_text())


COLLAPSED, FOLLOWING, INDEPENDENT = [2], [3], [1]  # PanelState, PlayState, LinkAxis


def plots_span_the_whole_mission(v: dict) -> list[dict]:
    """The time-series views, each checked to query and to draw all of mission time: the viewer's own x axis
    is a window around the cursor."""
    series = [x for x in v.values() if x["class"] == "TimeSeries"]
    for x in series:
        assert whole(x["ranges"])
        assert x["axis"]["TimeAxis:link"] == INDEPENDENT
        assert x["axis"]["TimeAxis:view_range"] == [{"start": None, "end": None}]
    return series


def entities(path) -> set[str]:
    return {chunk.entity_path for chunk in RrdReader(str(path)).stream()}


def column(path, entity: str, name: str) -> list:
    values = []
    for chunk in RrdReader(str(path)).stream().filter(content=entity):
        batch = chunk.to_record_batch()
        names = [c for c in batch.schema.names if c == name or c.endswith(f":{name}")]
        if names:  # the static chunk of a series (its name and colour) holds no samples
            values += batch.column(names[0]).to_pylist()
    return values


def whole(ranges) -> bool:
    return ranges is not None and {r["timeline"] for r in ranges} == {"mission_time", "cycle"} and all(
        r["range"] == {"start": None, "end": None} for r in ranges)


def test_plan_rrd_opens_on_the_whole_mission(flown):
    out, plan, _ = flown
    v = views(out / "plan.rrd")
    shown = panels(out / "plan.rrd")
    panel = shown["time"]
    assert panel["TimePanelBlueprint:timeline"] == ["mission_time"]
    assert panel["TimePanelBlueprint:play_state"] == FOLLOWING
    assert (shown["blueprint"], shown["selection"]) == (COLLAPSED, COLLAPSED)  # the views get the window
    series = plots_span_the_whole_mission(v)
    assert {x["origin"] for x in series} == {"/series/depth", "/series/speed_over_ground"}
    name, three = next((k, x) for k, x in v.items() if x["class"] == "3D")
    assert three["origin"] == "/world" and "depth ×" in name
    # the vehicle at the cursor: the 3-D view draws latest-at (no range of its own), and the vehicle is the only
    # thing in it along the timelines, so nothing else changes with the cursor
    assert three["ranges"] is None
    moving = {c.entity_path for c in RrdReader(str(out / "plan.rrd")).stream() if not c.is_static}
    assert {e for e in moving if e.startswith("/world/")} == {"/world/vehicle"}
    assert len(column(out / "plan.rrd", "/world/vehicle", "positions")) == len(plan["trajectory"]["t_s"])
    # the eye looks at the middle of the route (km from the start), from above; the grid lies on the deepest floor
    exaggeration = float(name.split("×")[1].rstrip(")"))
    x = np.array([w["x_m"] for w in plan["waypoints"]]) - plan["waypoints"][0]["x_m"]
    y = np.array([w["y_m"] for w in plan["waypoints"]]) - plan["waypoints"][0]["y_m"]
    target = three["eye"]["EyeControls3D:look_target"][0]
    assert x.min() / 1000 <= target[0] <= x.max() / 1000 and y.min() / 1000 <= target[1] <= y.max() / 1000
    assert three["eye"]["EyeControls3D:position"][0][2] > 0 and three["eye"]["EyeControls3D:eye_up"] == [[0, 0, 1]]
    deepest = float(read_plan_package(out).grid.depth.max())
    assert three["grid"]["LineGrid3D:plane"][0] == pytest.approx([0, 0, 1, -deepest / 1000 * exaggeration])
    labels = column(out / "plan.rrd", "/map/labels", "labels")[0]  # start, goal and a few between, spread out
    assert labels[0].endswith("start") and labels[-1].endswith("goal") and len(labels) <= 9
    depth = column(out / "plan.rrd", "/series/depth", "scalars")
    assert max(d[0] for d in depth) <= 0.0 and -min(d[0] for d in depth) == pytest.approx(
        plan["summary"]["max_dive_depth_m"], rel=1e-6)  # deeper is lower
    cycles = column(out / "plan.rrd", "/series/depth", "cycle")  # one step per glide cycle, alongside mission_time
    assert cycles == sorted(cycles) and set(cycles) == set(range(len(plan["waypoints"])))
    assert {"/map/sea/speed", "/map/sea/arrows", "/map/route", "/map/waypoints", "/world/seabed",
            "/world/trajectory", "/world/vehicle", "/geo/route", "/geo/waypoints"} <= entities(out / "plan.rrd")


def test_the_geographic_view_is_framed_on_the_route(flown):
    out, plan, _ = flown
    geo = next(x for x in views(out / "plan.rrd").values() if x["class"] == "Map")
    assert geo["origin"] == "/geo"
    zoom = geo["zoom"][0]
    lat = np.array([w["lat"] for w in plan["waypoints"]])
    lon = np.array([w["lon"] for w in plan["waypoints"]])
    world = 256.0 * 2.0 ** zoom  # Web Mercator: the world's width in pixels at this zoom
    y = np.log(np.tan(np.pi / 4 + np.radians(lat) / 2))
    pixels = max(np.ptp(lon) / 360.0, np.ptp(y) / (2 * math.pi)) * world
    assert 250 <= pixels <= 600  # the route fills a view of a window's quarter, neither a speck nor beyond it
    assert zoom < 12  # not tile zoom 16 around the start


def test_sim_rrd_carries_the_sea_it_was_flown_in(flown):
    out, plan, sim = flown
    path = out / "sim.rrd"
    names = entities(path)
    assert {"/map/truth/speed", "/map/truth/arrows", "/map/forecast/speed", "/map/planned", "/map/flown",
            "/map/fixes", "/map/misses", "/world/seabed", "/world/planned", "/world/flown", "/world/vehicle",
            "/series/depth", "/series/miss", "/series/speed_over_ground", "/series/current"} <= names
    assert {n for n in names if n.startswith("/map/events/")} == {f"/map/events/{k}" for k in range(len(sim["events"]))}
    misses = column(path, "/map/misses", "strips")[0]
    assert len(misses) == len(sim["surfacings"])
    for strip, s in zip(misses, sim["surfacings"], strict=True):  # planned → actual, km from the start
        length_km = math.dist(strip[0], strip[1])
        assert length_km * 1000 == pytest.approx(s["error_m"], abs=0.05)  # float32 km 300 km out: 3 cm a step
    mesh = column(path, "/world/seabed", "vertex_normals")
    assert mesh and len(mesh[0]) == len(column(path, "/world/seabed", "vertex_colors")[0])
    current = [c[0] for c in column(path, "/series/current", "scalars")]
    assert 0 < max(current) < 5
    v = views(path)
    shown = panels(path)
    assert (shown["blueprint"], shown["selection"]) == (COLLAPSED, COLLAPSED)
    series = plots_span_the_whole_mission(v)
    assert {x["origin"] for x in series} == {"/series/depth", "/series/miss", "/series/speed_over_ground",
                                             "/series/current"}


def test_a_surfacing_miss_is_measured_from_where_its_command_surfaces_in_the_forecast(flown):
    """Where the pilot cut a dive short of the solved one (the seabed, the deepest dive allowed), its cycle was
    never meant to reach the waypoint: the miss is from where the forecast brings that command up (re-flown here
    with the RK4 of the tests), so it measures the forecast's error, not the cut."""
    out, _, sim = flown
    package = read_plan_package(out)
    grid, glide = package.grid, package.vehicle
    s = sim["surfacings"]
    cut = 0
    for before, after in zip(s, s[1:]):
        c = before["command"]
        ex, ey = fly(grid, before["actual"]["x_m"], before["actual"]["y_m"], c["heading_deg"], c["dive_depth_m"], glide)
        length = math.dist((before["actual"]["x_m"], before["actual"]["y_m"]), (ex, ey))
        assert math.dist((ex, ey), (after["planned"]["x_m"], after["planned"]["y_m"])) <= 0.01 * length + 1.0
        target = c["target_xy_m"]
        cut += math.dist((ex, ey), target) > 0.1 * length
    assert cut >= 5  # the run has cycles that were never meant to reach their waypoint


def test_sim_mcap_has_the_environment_the_track_and_the_misses(flown):
    out, _, sim = flown
    with open(out / "sim.mcap", "rb") as f:
        messages = [(c.topic, json.loads(m.data)) for _, c, m in make_reader(f).iter_messages()]
    topics = {t for t, _ in messages}
    assert {"/environment/currents", "/environment/bathymetry", "/environment/forecast_currents", "/sim/flown",
            "/sim/fixes", "/sim/track"} <= topics
    misses = [m for t, m in messages if t == "/sim/miss"]
    assert [m["miss_m"] for m in misses] == pytest.approx([s["error_m"] for s in sim["surfacings"]])
    flown_line = next(m for t, m in messages if t == "/sim/flown")
    coords = json.loads(flown_line["geojson"])["geometry"]["coordinates"]
    assert coords[0] == pytest.approx([sim["surfacings"][0]["actual"]["lon"], sim["surfacings"][0]["actual"]["lat"]],
                                      abs=1e-6)


def test_events_appear_as_labelled_markers(tmp_path):
    calm = np.zeros((20, 30))
    depth = np.full(calm.shape, 800.0)
    still = write_grid_nc(tmp_path / "still.nc", calm, calm, depth)
    against = write_grid_nc(tmp_path / "against.nc", calm - 0.9, calm, depth)
    out = tmp_path / "plan"
    assert run_cli("plan", "--grid", still, "--start-cell", "1,10", "--goal-cell", "28,10", "--speed", "0.4",
                   "--formats", "json", "--out", out).returncode == 0
    assert run_cli("simulate", out, "--grid", against).returncode == 1
    sim = json.loads((out / "sim.json").read_text())
    assert sim["events"]
    labels = column(out / "sim.rrd", "/map/events/0", "labels")
    assert labels and labels[0][0] == sim["events"][0]["message"]
