"""Zones and via points carried past the plan: re-planned at the surface, flown, drawn in every file (read back by
fastkml, mcap, rerun and json), exported again, and planned over an ensemble on a real dask cluster."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from conftest import run_cli
from forecasts import SPEED, START, sea, wall, write_forecast
from matplotlib.path import Path as Polygon
from pyproj import Transformer

from glidermission.ocean import write_grid

ZONE_CELLS = (11, 20, 29, 23.6)  # columns 11..29 over rows 20..23 (km): the calm water north of the wall, its top half
VIA = (33, 4)


def ring(grid, x0, y0, x1, y1) -> list[list[float]]:
    """A rectangle given in cells, as a closed lon/lat ring."""
    to = Transformer.from_crs(grid.crs, "EPSG:4326", always_xy=True)
    lon, lat = to.transform(grid.x[0] + np.array([x0, x1, x1, x0, x0]) * 1000.0,
                            grid.y[0] + np.array([y0, y0, y1, y1, y0]) * 1000.0)
    return [[float(a), float(b)] for a, b in zip(lon, lat)]


def zone_cells(grid, polygon) -> np.ndarray:
    points = np.stack([grid.lon.ravel(), grid.lat.ravel()], axis=1)
    return Polygon(polygon).contains_points(points, radius=1e-9).reshape(grid.shape) | \
        Polygon(polygon).contains_points(points, radius=-1e-9).reshape(grid.shape)


SEA = sea()


def cells_of(xs, ys) -> tuple[np.ndarray, np.ndarray]:
    """The re-plan sea's cells under points, counted from its own origin."""
    return (np.rint((np.asarray(xs) - SEA.x[0]) / 1000.0).astype(int),
            np.rint((np.asarray(ys) - SEA.y[0]) / 1000.0).astype(int))


@pytest.fixture(scope="module")
def walled(tmp_path_factory):
    base = tmp_path_factory.mktemp("zoned")
    grid = sea()
    write_grid(grid, base / "still.nc")
    truth, calm = wall(grid), np.zeros(grid.shape)
    write_forecast(base / "truth.nc", grid, [truth, truth], [calm, calm], [0.0, 96.0], None)
    write_forecast(base / "f6h.nc", grid, [truth, truth], [calm, calm], [6.0, 96.0], "2020-01-01T06:00:00Z")
    polygon = ring(grid, *ZONE_CELLS)
    (base / "zone.geojson").write_text(json.dumps({"type": "Feature", "properties": {"name": "Wind farm"},
                                                   "geometry": {"type": "Polygon", "coordinates": [polygon]}}))
    lat, lon = grid.lat[VIA[1], VIA[0]], grid.lon[VIA[1], VIA[0]]
    result = run_cli("plan", "--grid", base / "still.nc", "--start-cell", "2,8", "--goal-cell", "37,8", "--speed",
                     str(SPEED), "--start-time", START, "--out", base / "plan", "--avoid", base / "zone.geojson",
                     "--via", f"{lat},{lon}", "--formats", "json,geojson,kml,plan,mcap,rrd,waypoints")
    assert result.returncode == 0, result.stderr
    return base, grid, polygon, zone_cells(grid, polygon)


def test_a_re_plan_at_the_surface_keeps_the_zones_and_the_via_points_ahead(walled, tmp_path):
    base, grid, _, mask = walled
    assert mask.sum() >= 40
    result = run_cli("simulate", base / "plan", "--truth-currents", base / "truth.nc", "--replan", "--forecast",
                     base / "f6h.nc", "--out", tmp_path / "r")
    assert result.returncode == 0, result.stderr
    sim = json.loads((tmp_path / "r" / "sim.json").read_text())
    made = [r for r in sim["replans"] if r["waypoints"] and r["forecast"] == "f6h.nc"]
    assert made and sim["arrived"]
    for r in made:  # every re-planned route keeps out of the zone and still goes through the via point
        x, y = cells_of([w["x_m"] for w in r["waypoints"]], [w["y_m"] for w in r["waypoints"]])
        assert not mask[y, x].any()
        assert [(xi, yi) for xi, yi, w in zip(x, y, r["waypoints"]) if w["kind"] == "via"] == [VIA]
    x, y = cells_of(sim["track"]["x_m"], sim["track"]["y_m"])
    assert not mask[y, x].any()  # nor does the track the vehicle flew through the truth
    assert max(sim["track"]["y_m"]) > grid.y[17] + 500.0  # it did go round the wall, north, below the zone
    near = np.hypot(np.array(sim["track"]["x_m"]) - grid.x[VIA[0]], np.array(sim["track"]["y_m"]) - grid.y[VIA[1]])
    assert near.min() <= 1000.0


def test_zones_are_drawn_in_every_file(walled):
    from fastkml import kml
    from mcap.reader import make_reader
    from rerun.chunk import RrdReader

    base, _, polygon, _ = walled
    out = base / "plan"
    features = json.loads((out / "plan.geojson").read_text())["features"]
    zone = [f for f in features if f["properties"].get("kind") == "no-go zone"]
    assert len(zone) == 1 and zone[0]["properties"]["name"] == "Wind farm"
    assert np.allclose(zone[0]["geometry"]["coordinates"][0], polygon)
    doc = kml.KML.from_string((out / "plan.kml").read_bytes())

    def placemarks(node):
        for f in getattr(node, "features", None) or ():
            yield f
            yield from placemarks(f)

    marks = {p.name: p for p in placemarks(doc)}
    shape = marks["Wind farm"].geometry.__geo_interface__
    assert shape["type"] in ("Polygon", "MultiPolygon", "GeometryCollection")
    outer = (shape["geometries"][0] if "geometries" in shape else shape)["coordinates"]
    outer = outer[0][0] if shape["type"] == "MultiPolygon" else outer[0]
    assert np.allclose(np.array(outer)[:, :2], polygon)
    fence = json.loads((out / "mission.plan").read_text())["geoFence"]["polygons"]
    assert len(fence) == 1 and fence[0]["inclusion"] is False
    assert np.allclose(fence[0]["polygon"], [[lat, lon] for lon, lat in polygon[:-1]])
    with open(out / "plan.mcap", "rb") as f:
        drawn = [json.loads(json.loads(m.data)["geojson"]) for _, c, m in make_reader(f).iter_messages()
                 if c.topic == "/plan/route"]
    assert any(f["properties"].get("name") == "Wind farm" for d in drawn for f in d["features"])
    strips = []
    for chunk in RrdReader(str(out / "plan.rrd")).stream().filter(content="/map/zones"):
        strips += chunk.to_record_batch().to_pylist()
    assert strips
    kinds = [w["kind"] for w in json.loads((out / "plan.json").read_text())["waypoints"]]
    assert kinds.count("via") == 1


def test_export_from_the_plan_folder_keeps_the_zones(walled, tmp_path):
    base, _, polygon, _ = walled
    result = run_cli("export", base / "plan", "--formats", "kml,slocum", "--out", tmp_path / "x")
    assert result.returncode == 0, result.stderr
    text = (tmp_path / "x" / "plan.kml").read_text()
    assert "<name>Wind farm</name>" in text and "<Polygon>" in text
    goto = (tmp_path / "x" / "goto_l10.ma").read_text()
    assert "(via)" in goto  # the Slocum goto list follows the via point


def test_an_ensemble_keeps_every_member_out_of_the_zones_and_through_the_via_points(walled, tmp_path):
    base, grid, _, mask = walled
    lat, lon = grid.lat[VIA[1], VIA[0]], grid.lon[VIA[1], VIA[0]]
    result = run_cli("ensemble", "--grid", base / "still.nc", "--perturb", "2", "--current-noise", "0.05",
                     "--start-cell", "2,8", "--goal-cell", "37,8", "--speed", str(SPEED), "--avoid",
                     base / "zone.geojson", "--via", f"{lat},{lon}", "--workers", "1", "--out", tmp_path / "e",
                     "--formats", "json", timeout=600)
    assert result.returncode == 0, result.stderr
    doc = json.loads((tmp_path / "e" / "ensemble.json").read_text())
    runs = [r for r in doc["results"] if r["feasible"]]
    assert len(runs) == 2
    robust = json.loads((tmp_path / "e" / "robust" / "plan.json").read_text())
    cells = np.array(robust["path_cells"])
    assert not mask[cells[:, 1], cells[:, 0]].any() and list(VIA) in cells.tolist()
    assert robust["zones"][0]["name"] == "Wind farm"


def _vehicle(args: list[str], log):
    import subprocess
    import sys

    import linkkit

    port = linkkit.free_port()
    proc = subprocess.Popen([sys.executable, "-m", "glidermission", "vehicle", *map(str, args), "--speed", str(SPEED),
                             "--listen", f"udpin:127.0.0.1:{port}", "--speedup", "40000", "--log", str(log)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert "simulated glider" in proc.stdout.readline()
    return proc, port


def _pymavlink(port: int):
    from pymavlink import mavutil

    link = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=250, dialect="common")
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        link.mav.heartbeat_send(6, 8, 0, 0, 0)  # a GCS
        msg = link.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5)
        if msg is not None and msg.get_srcSystem() != 250:
            return link, (msg.get_srcSystem(), msg.get_srcComponent())
    raise AssertionError("no heartbeat from the vehicle")


def _said(log) -> list[str]:
    from mcap.reader import make_reader

    with open(log, "rb") as f:
        return [json.loads(m.data)["message"] for _, c, m in make_reader(f).iter_messages()
                if c.topic == "/vehicle/status"]


def test_upload_gives_the_vehicle_the_zones_as_its_fence(walled, tmp_path):
    """pymavlink, as any ground station would, reads the fence back from the vehicle (mission type FENCE)."""
    base, _, polygon, _ = walled
    proc, port = _vehicle(["--plan", base / "plan"], tmp_path / "vehicle.mcap")
    try:
        result = run_cli("upload", base / "plan", "--to", f"udpout:127.0.0.1:{port}", timeout=120)
        assert result.returncode == 0, result.stderr
        assert "fence: 1 exclusion polygons (4 vertices) uploaded and verified" in result.stdout
        link, target = _pymavlink(port)
        link.mav.mission_request_list_send(*target, 1)
        count = link.recv_match(type="MISSION_COUNT", blocking=True, timeout=5)
        assert count is not None and count.mission_type == 1 and count.count == 4
        vertices = []
        for seq in range(count.count):
            link.mav.mission_request_int_send(*target, seq, 1)
            item = link.recv_match(type="MISSION_ITEM_INT", blocking=True, timeout=5)
            assert item.command == 5002 and item.param1 == 4 and item.mission_type == 1
            vertices.append([item.y / 1e7, item.x / 1e7])
        link.mav.mission_ack_send(*target, 0, 1)
        assert np.allclose(vertices, polygon[:-1], atol=2e-7)
        link.close()
        again = run_cli("upload", base / "plan" / "mission.plan", "--to", f"udpout:127.0.0.1:{port}", timeout=120)
        assert again.returncode == 0 and "fence: 1 exclusion polygons" in again.stdout, again.stderr  # its geoFence
    finally:
        proc.terminate()
        proc.communicate(timeout=20)
    assert any(text == "fence of 1 exclusion polygons accepted" for text in _said(tmp_path / "vehicle.mcap"))


def test_a_vehicle_that_surfaces_inside_its_fence_says_so(walled, tmp_path):
    """A fence laid round the goal by pymavlink; the plan knows nothing of it, and the vehicle says where it came up
    inside it."""
    base, grid, _, _ = walled
    plan = tmp_path / "plain"
    assert run_cli("plan", "--grid", base / "still.nc", "--start-cell", "2,8", "--goal-cell", "37,8", "--speed",
                   str(SPEED), "--start-time", START, "--out", plan, "--formats", "json,waypoints").returncode == 0
    around = ring(grid, 34.5, 5.5, 39.0, 10.5)[:-1]
    log = tmp_path / "vehicle.mcap"
    proc, port = _vehicle(["--grid", base / "still.nc"], log)
    try:
        link, target = _pymavlink(port)
        link.mav.mission_count_send(*target, len(around), 1)
        sent = 0
        while True:
            msg = link.recv_match(type=["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"], blocking=True,
                                  timeout=5)
            assert msg is not None, "the vehicle stopped asking for the fence"
            if msg.get_type() == "MISSION_ACK":
                assert msg.type == 0 and msg.mission_type == 1 and sent == len(around)
                break
            lon, lat = around[msg.seq]
            link.mav.mission_item_int_send(*target, msg.seq, 5, 5002, 0, 1, len(around), 0, 0, 0,
                                           int(round(lat * 1e7)), int(round(lon * 1e7)), 0, 1)
            sent = max(sent, msg.seq + 1)
        link.close()
        result = run_cli("upload", plan, "--to", f"udpout:127.0.0.1:{port}", "--monitor", timeout=180)
        assert result.returncode == 0, result.stderr
    finally:
        proc.terminate()
        proc.communicate(timeout=20)
    inside = [text for text in _said(log) if text.startswith("surfaced inside no-go fence polygon 1")]
    assert inside
    lat, lon = (float(v) for v in inside[-1].rsplit(" at ", 1)[1].split(","))
    assert Polygon(around + [around[0]]).contains_point((lon, lat))


def test_the_ground_station_re_plans_over_mavlink_round_the_zone_and_through_the_via_point(walled, tmp_path):
    """The vehicle flies in the wall's currents; at each surfacing the station re-plans with the newest forecast in
    a folder and uploads the new mission: every fix the vehicle reports keeps out of the zone's cells, and one of
    them is at the via point."""
    import shutil

    from mcap.reader import make_reader

    base, grid, _, mask = walled
    folder = tmp_path / "forecasts"
    folder.mkdir()
    shutil.copy(base / "f6h.nc", folder)
    log = tmp_path / "vehicle.mcap"
    proc, port = _vehicle(["--grid", base / "truth.nc", "--surface-wait", "0.4"], log)
    try:
        result = run_cli("upload", base / "plan", "--to", f"udpout:127.0.0.1:{port}", "--monitor", "--replan",
                         "--forecast-dir", folder, "--record", tmp_path / "telemetry.mcap", timeout=240)
    finally:
        proc.terminate()
        proc.communicate(timeout=20)
    assert result.returncode == 0, result.stderr
    assert sum(line.strip().startswith("re-planned with f6h.nc") for line in result.stdout.splitlines()) == 1
    with open(log, "rb") as f:
        fixes = [json.loads(m.data) for _, c, m in make_reader(f).iter_messages() if c.topic == "/vehicle/fixes"]
    to = Transformer.from_crs("EPSG:4326", grid.crs, always_xy=True)
    x, y = to.transform([f["longitude"] for f in fixes], [f["latitude"] for f in fixes])
    ix, iy = cells_of(x, y)
    assert len(fixes) > 10 and not mask[iy.clip(0, grid.rows - 1), ix.clip(0, grid.cols - 1)].any()
    assert np.hypot(np.array(x) - grid.x[VIA[0]], np.array(y) - grid.y[VIA[1]]).min() <= 1000.0
    assert max(y) > grid.y[17] + 500.0  # round the wall, north, below the zone
