"""Slocum, Seaglider and KML files read back by parsers written here from the formats (KML through fastkml)."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from conftest import reported, run_cli
from pyproj import Geod
from slocum_files import mafile, numbered

MISSION = Path(__file__).parents[1] / "src" / "glidermission" / "missions" / "paper" / "14x25.toml"
GEOD = Geod(ellps="WGS84")


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    out = tmp_path_factory.mktemp("glider") / "out"
    result = run_cli("plan", MISSION, "--out", out, "--formats", "json,slocum,seaglider,kml")
    assert result.returncode == 0, result.stderr
    return out, json.loads((out / "plan.json").read_text())


def degrees(text: str) -> float:
    """Signed (D)DDMM.MMMM → decimal degrees."""
    value = abs(float(text))
    whole = math.floor(value / 100.0)
    return math.copysign(whole + (value - 100.0 * whole) / 60.0, float(text) if float(text) else 1.0)


def miss_m(lat, lon, plan_lat, plan_lon) -> np.ndarray:
    """Geodesic distance on WGS84 between the file's positions and the plan's."""
    return np.asarray(GEOD.inv(np.asarray(lon), np.asarray(lat), np.asarray(plan_lon), np.asarray(plan_lat))[2])


def test_ddmm_reads_back_to_a_fifth_of_a_metre():
    from glidermission.export.glider_files import ddmm

    for value in (0.0, 24.5, -74.19, 59.999999, -0.0000001, 179.99999999, -179.5, 45.12345678, -33.000001):
        back = degrees(ddmm(value))
        assert abs(back - value) * 111_320.0 < 0.2, (value, ddmm(value))
    assert ddmm(24.5) == "2430.0000" and ddmm(-74.19) == "-7411.4000"


def test_goto_lists_hold_the_surfacings_in_route_order(planned):
    out, doc = planned
    wps = doc["waypoints"]
    lats, lons, declared = [], [], 0
    for path in numbered(out, "goto_l"):
        name, args, points = mafile(path)
        assert name == "goto_list"
        assert args["num_waypoints"] == len(points) <= 8
        assert args["num_legs_to_run"] == -2 and args["list_stop_when"] == 7
        declared += int(args["num_waypoints"])
        for point in points:
            lon, lat = point.split()
            lons.append(degrees(lon))
            lats.append(degrees(lat))
    assert declared == len(wps) - 1 > 8  # after the start, over more than one file
    d = miss_m(lats, lons, [w["lat"] for w in wps[1:]], [w["lon"] for w in wps[1:]])
    assert d.max() < 0.2


def test_yo_targets_are_never_deeper_than_a_dive_of_their_segment(planned):
    out, doc = planned
    wps, vehicle = doc["waypoints"], doc["vehicle"]
    dives = np.array([w["dive_depth_m"] for w in wps[:-1]])
    covered = []
    for path in numbered(out, "yo"):
        name, args, _ = mafile(path)
        assert name == "yo"
        first, last = map(int, re.search(r"from waypoint (\d+) to waypoint (\d+)", path.read_text()).groups())
        covered += list(range(first, last))
        target = args["d_target_depth"]
        assert target <= dives[first:last].min() + 1e-9
        assert dives[first:last].min() - target < 0.1 + 1e-9  # as planned, to the decimetre below
        assert dives[first:last].max() - dives[first:last].min() <= 10.0 + 1e-9
        assert args["d_target_altitude"] == pytest.approx(vehicle["bottom_clearance_m"])
        assert args["d_pitch_value"] < 0 < args["c_pitch_value"]
    assert covered == list(range(len(dives)))  # every cycle, once, in order


def test_seaglider_targets_chain_to_the_goal(planned):
    out, doc = planned
    wps = doc["waypoints"]
    targets = {}
    order = []
    for line in (out / "targets").read_text().splitlines():
        if not line.strip() or line.startswith("/"):
            continue
        name, *fields = line.split()
        targets[name] = dict(f.split("=", 1) for f in fields)
        order.append(name)
    assert len(order) == len(wps) - 1
    chain, name = [order[0]], order[0]
    while targets[name]["goto"] != name:  # the last target points at itself
        name = targets[name]["goto"]
        assert name not in chain
        chain.append(name)
    assert chain == order
    lat = [degrees(targets[n]["lat"]) for n in order]
    lon = [degrees(targets[n]["lon"]) for n in order]
    assert miss_m(lat, lon, [w["lat"] for w in wps[1:]], [w["lon"] for w in wps[1:]]).max() < 0.2
    assert all(float(targets[n]["radius"]) > 0 for n in order)
    d_tgt = [float(line.split(",")[1]) for line in (out / "cmdfile.segments").read_text().splitlines()
             if line.startswith("$D_TGT,")]
    yo = [mafile(p)[1]["d_target_depth"] for p in numbered(out, "yo")]
    assert d_tgt == yo


def test_kml_reads_back_through_fastkml(planned):
    from fastkml import kml

    out, doc = planned
    wps, traj = doc["waypoints"], doc["trajectory"]
    document = kml.KML.from_string((out / "plan.kml").read_bytes()).features[0]
    marks = {f.name: f for f in document.features}
    points = [marks[f"{w['index']} {w['kind']}"] for w in wps]
    lon, lat = zip(*[p.geometry.coords[0][:2] for p in points])
    assert miss_m(lat, lon, [w["lat"] for w in wps], [w["lon"] for w in wps]).max() < 0.2
    for w, p in zip(wps[:-1], points[:-1]):
        data = {d.name: d.value for d in p.extended_data.elements}
        assert float(data["dive_depth_m"]) == pytest.approx(w["dive_depth_m"], abs=1e-3)
        assert data["eta_utc"] == w["eta_utc"]
    route = np.array(marks["route"].geometry.coords)
    assert len(route) == len(wps) and np.all(route[:, 2] == 0)
    saw = np.array(marks["sawtooth"].geometry.coords)
    assert np.allclose(saw[:, 2], -np.asarray(traj["z_m"]), atol=0.01)
    assert saw[:, 2].max() <= 0 and -saw[:, 2].min() == pytest.approx(max(traj["z_m"]), abs=0.01)
    assert miss_m(saw[:, 1], saw[:, 0], traj["lat"], traj["lon"]).max() < 0.2


def test_a_later_plan_leaves_no_numbered_file_of_an_earlier_one(planned, tmp_path):
    out, doc = planned
    folder = tmp_path / "plan"
    stale = [folder / "goto_l42.ma", folder / "yo77.ma"]
    folder.mkdir()
    for path in stale:
        path.write_text("behavior_name=goto_list\n")
    result = run_cli("plan", MISSION, "--out", folder, "--formats", "json,slocum")
    assert result.returncode == 0, result.stderr
    assert not any(p.exists() for p in stale)
    assert {p.name for p in folder.glob("*.ma")} == {p.name for p in out.glob("*.ma")}


def test_export_writes_glider_files_into_an_existing_plan_folder(planned, tmp_path):
    out, _ = planned
    target = tmp_path / "exported"
    result = run_cli("export", out, "--formats", "kml,seaglider", "--out", target)
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in target.iterdir()) == ["cmdfile.segments", "plan.kml", "targets"]
    assert (target / "targets").read_text() == (out / "targets").read_text()


def test_a_grid_without_crs_is_refused_in_one_line(tmp_path):
    ny, nx = 6, 9
    xr.Dataset({"u": (("y", "x"), np.full((ny, nx), 0.05)), "v": (("y", "x"), np.zeros((ny, nx))),
                "depth": (("y", "x"), np.full((ny, nx), 500.0))},
               coords={"x": np.arange(nx) * 2000.0, "y": np.arange(ny) * 2000.0}).to_netcdf(tmp_path / "g.nc")
    for formats in ("slocum", "json,kml", "seaglider"):
        out = tmp_path / f"out-{formats}"
        result = run_cli("plan", "--grid", tmp_path / "g.nc", "--start-cell", "0,0", "--goal-cell", "8,5",
                         "--out", out, "--formats", formats)
        assert result.returncode == 2
        lines = reported(result.stderr)
        assert len(lines) == 1 and "crs" in lines[0] and "Traceback" not in result.stderr
        assert formats.split(",")[-1] in lines[0]
        assert not out.exists()
    result = run_cli("plan", "--grid", tmp_path / "g.nc", "--start-cell", "0,0", "--goal-cell", "8,5",
                     "--out", tmp_path / "plain")
    assert result.returncode == 0, result.stderr
    result = run_cli("export", tmp_path / "plain", "--formats", "kml")
    assert result.returncode == 2 and len(reported(result.stderr)) == 1
    assert not (tmp_path / "plain" / "plan.kml").exists()
