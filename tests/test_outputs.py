"""Mission files, the MCAP log and the Rerun recording, each read back by another library."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import run_cli
from jsonschema import Draft202012Validator

SCHEMAS = Path(__file__).parents[1] / "schemas"
RERUN = str(Path(sys.executable).with_name("rerun"))


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "out"
    result = run_cli("plan", "--out", out)
    assert result.returncode == 0, result.stderr
    return out, json.loads((out / "plan.json").read_text())


def test_all_formats_are_written(demo):
    out, _ = demo
    names = {p.name for p in out.iterdir()}
    assert names == {"plan.json", "grid.nc", "plan.geojson", "mission.waypoints", "mission.plan", "plan.mcap",
                     "plan.rrd"}


def test_waypoints_file_reads_back_through_mavwp(demo):
    os.environ["MAVLINK20"] = "1"
    from pymavlink import mavwp

    out, plan = demo
    text = (out / "mission.waypoints").read_text()
    assert text.startswith("QGC WPL 110\n")
    assert all(len(line.split("\t")) == 12 for line in text.splitlines()[1:])
    loader = mavwp.MAVWPLoader()
    count = loader.load(str(out / "mission.waypoints"))
    waypoints = plan["waypoints"]
    assert count == 2 + 2 * (len(waypoints) - 1)
    home = loader.wp(0)
    assert (home.x, home.y, home.z) == (pytest.approx(waypoints[0]["lat"], abs=1e-7),
                                        pytest.approx(waypoints[0]["lon"], abs=1e-7), 0)
    speed = loader.wp(1)
    assert speed.command == 178 and speed.param2 == pytest.approx(plan["vehicle"]["speed_mps"])
    for k in range(len(waypoints) - 1):
        deep = loader.wp(2 + 2 * k)
        surf = loader.wp(3 + 2 * k)
        assert deep.command == 16 and deep.frame == 3
        assert deep.z == pytest.approx(-waypoints[k]["dive_depth_m"], abs=1e-6)
        assert deep.param4 == pytest.approx(waypoints[k]["heading_deg"], abs=1e-5)
        assert surf.z == 0 and math.isnan(surf.param4)
        assert surf.x == pytest.approx(waypoints[k + 1]["lat"], abs=1e-7)
        assert surf.y == pytest.approx(waypoints[k + 1]["lon"], abs=1e-7)


def test_deepest_point_is_the_cycles_half_time(demo):
    """At a fixed pitch the V is symmetric in time: the deepest item is where the vehicle is half-way through the
    cycle, between the two surfacings."""
    from pyproj import Geod

    out, plan = demo
    rows = [line.split("\t") for line in (out / "mission.waypoints").read_text().splitlines()[1:]]
    geod = Geod(ellps="WGS84")
    w = plan["waypoints"]
    apexes = plan["apexes"]
    for k in range(len(w) - 1):
        lat, lon = float(rows[2 + 2 * k][8]), float(rows[2 + 2 * k][9])
        assert (lat, lon) == (pytest.approx(apexes["lat"][k], abs=1e-7), pytest.approx(apexes["lon"][k], abs=1e-7))
        assert apexes["t_s"][k] == pytest.approx((w[k]["eta_s"] + w[k + 1]["eta_s"]) / 2, abs=10.0)
        _, _, a = geod.inv(w[k]["lon"], w[k]["lat"], lon, lat)
        _, _, b = geod.inv(lon, lat, w[k + 1]["lon"], w[k + 1]["lat"])
        _, _, chord = geod.inv(w[k]["lon"], w[k]["lat"], w[k + 1]["lon"], w[k + 1]["lat"])
        assert a < chord and b < chord


def test_plan_file_follows_qgroundcontrol_rules_and_holds_the_same_items(demo):
    from glidermission.export.mission_files import read_plan, read_waypoints

    out, _ = demo
    doc = json.loads((out / "mission.plan").read_text())
    Draft202012Validator(json.loads((SCHEMAS / "qgc-plan.schema.json").read_text())).validate(doc)
    assert doc["mission"]["vehicleType"] == 12
    assert all(len(i["params"]) == 7 and "Altitude" not in i for i in doc["mission"]["items"])
    a = read_plan(out / "mission.plan")
    b = read_waypoints(out / "mission.waypoints")
    assert len(a) == len(b) and all(x.same_as(y) for x, y in zip(a, b))


# From Foxglove's schema reference (docs.foxglove.dev/docs/visualization/message-schemas), written out here.
FOXGLOVE_FIELDS = {
    "foxglove.LocationFix": {"timestamp", "frame_id", "latitude", "longitude", "altitude", "position_covariance",
                             "position_covariance_type"},
    "foxglove.Log": {"timestamp", "level", "message", "name", "file", "line"},
    "foxglove.GeoJSON": {"geojson"},
    "foxglove.FrameTransform": {"timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"},
    "foxglove.SceneUpdate": {"deletions", "entities"},
    "foxglove.Grid": {"timestamp", "frame_id", "pose", "column_count", "cell_size", "row_stride", "cell_stride",
                      "fields", "data"},
}
OPTIONAL = {"heading", "color"}  # LocationFix's newer optional fields


def _messages(path):
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        return summary, [(s, c, m) for s, c, m in reader.iter_messages()]


def test_mcap_reads_back_and_every_message_validates(demo):
    out, plan = demo
    summary, messages = _messages(out / "plan.mcap")
    topics = {c.topic for _, c, _ in messages}
    assert {"/plan/route", "/plan/waypoints", "/plan/trajectory", "/tf", "/environment/currents",
            "/environment/bathymetry", "/plan/commands", "/plan/summary", "/log"} <= topics
    validators = {}
    for schema, channel, message in messages:
        assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
        data = json.loads(message.data)
        validators.setdefault(schema.name, Draft202012Validator(json.loads(schema.data))).validate(data)
        if schema.name in FOXGLOVE_FIELDS:  # the fields Foxglove documents for its message, no more, no fewer
            assert FOXGLOVE_FIELDS[schema.name] <= set(data) <= FOXGLOVE_FIELDS[schema.name] | OPTIONAL, schema.name
    from datetime import UTC, datetime

    currents_time = datetime(2016, 1, 26, tzinfo=UTC)  # the demo currents' snapshot: the default start
    assert min(m.log_time for _, _, m in messages) == int(currents_time.timestamp()) * 1_000_000_000
    fixes = [json.loads(m.data) for _, c, m in messages if c.topic == "/plan/waypoints"]
    assert len(fixes) == len(plan["waypoints"])
    start_ns = messages[0][2].log_time
    etas = [m.log_time - start_ns for _, c, m in messages if c.topic == "/plan/waypoints"]
    assert etas[-1] == pytest.approx(plan["summary"]["travel_time_s"] * 1e9, abs=1e3)
    grid = next(json.loads(m.data) for _, c, m in messages if c.topic == "/environment/bathymetry")
    import base64

    fields = {f["name"]: f["offset"] // 4 for f in grid["fields"]}
    assert set(fields) == {"depth", "glidable", "filled_currents"} and grid["cell_stride"] == 4 * len(fields)
    values = np.frombuffer(base64.b64decode(grid["data"]), dtype=np.float32).reshape(-1, len(fields))
    assert len(values) == plan["grid"]["rows"] * plan["grid"]["cols"] == grid["column_count"] * plan["grid"]["rows"]
    depth, glidable = values[:, fields["depth"]], values[:, fields["glidable"]]
    water = np.isfinite(depth) & (depth > 0)
    np.testing.assert_array_equal(glidable > 0, water & (depth >= plan["grid"]["min_glidable_depth_m"]))
    assert int((values[:, fields["filled_currents"]] > 0).sum()) == plan["currents"]["filled_cells"] > 0


def test_rerun_checks_the_mcap(demo):
    out, _ = demo
    done = subprocess.run([RERUN, "mcap", "check", str(out / "plan.mcap")], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr


KILLED_WRITER = """
import sys
from pathlib import Path
from glidermission.record.mcap_log import McapLog
log = McapLog(Path(sys.argv[1]))
log.topic("/log", "foxglove.Log")
i = 0
while True:
    log.write("/log", i, {"timestamp": {"sec": 0, "nsec": i % 1000}, "level": 2, "message": f"{i:08d}" + "x" * 500,
                          "name": "", "file": "", "line": 0})
    i += 1
    print(i, flush=True)
"""


def test_a_killed_writer_loses_at_most_the_open_chunk(tmp_path):
    from mcap.reader import NonSeekingReader

    from glidermission.record.mcap_log import CHUNK_SIZE

    path = tmp_path / "killed.mcap"
    child = subprocess.Popen([sys.executable, "-c", KILLED_WRITER, str(path)], stdout=subprocess.PIPE, text=True)
    written = 0
    for line in child.stdout:
        written = int(line)
        if written >= 3000:
            break
    child.send_signal(signal.SIGKILL)
    child.wait()
    recovered = []
    with open(path, "rb") as f:
        try:
            for _, _, message in NonSeekingReader(f).iter_messages(log_time_order=False):
                recovered.append(message)
        except Exception:  # the unfinished chunk at the end of a killed file
            pass
    # nothing lost beyond the open chunk; the writer may have added more after the 3000th line was read
    per_chunk = CHUNK_SIZE // 500 + 1
    assert len(recovered) >= written - per_chunk - 2
    assert [m.sequence for m in recovered] == list(range(1, len(recovered) + 1))


def test_rrd_verifies_and_reads_back(demo):
    import re

    from blueprints import views
    from rerun.chunk import RrdReader

    out, plan = demo
    names = [name for name, view in views(out / "plan.rrd").items() if view["class"] == "3D"]
    exaggeration = float(re.search(r"depth ×([0-9.]+)", names[0]).group(1))  # the view says its scale
    done = subprocess.run([RERUN, "rrd", "verify", str(out / "plan.rrd")], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr

    def column(entity, name):
        values = []
        for chunk in RrdReader(str(out / "plan.rrd")).stream().filter(content=entity):
            batch = chunk.to_record_batch()
            col = next(c for c in batch.schema.names if c.endswith(name))
            values.extend(batch.column(col).to_pylist())
        return values

    strips = column("/world/trajectory", "strips")
    points = np.array(strips[0][0])
    deepest = -points[:, 2].min() * 1000.0 / exaggeration
    assert deepest == pytest.approx(plan["summary"]["max_dive_depth_m"], rel=1e-5)
    route = column("/map/route", "strips")
    assert len(route[0][0]) == len(plan["path_cells"])


def test_start_time_moves_every_stamp(tmp_path):
    result = run_cli("plan", "--out", tmp_path / "o", "--formats", "json,mcap", "--start-time",
                     "2024-06-01T12:00:00Z", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    plan = json.loads((tmp_path / "o" / "plan.json").read_text())
    assert plan["start_time"] == "2024-06-01T12:00:00.000Z" and plan["waypoints"][0]["eta_utc"].startswith("2024-06-01")
    _, messages = _messages(tmp_path / "o" / "plan.mcap")
    assert min(m.log_time for _, _, m in messages) == 1717243200 * 1_000_000_000
    bad = run_cli("plan", "--out", tmp_path / "b", "--start-time", "noon", cwd=tmp_path)
    assert bad.returncode == 2 and "--start-time" in bad.stderr and not (tmp_path / "b").exists()


def test_formats_choose_a_subset(tmp_path):
    result = run_cli("plan", "--out", tmp_path / "o", "--formats", "waypoints,json", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert {p.name for p in (tmp_path / "o").iterdir()} == {"plan.json", "grid.nc", "mission.waypoints"}


def test_review_without_a_display_prints_the_command(demo):
    out, _ = demo
    env_display = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    done = subprocess.run([sys.executable, "-m", "glidermission", "review", str(out)], capture_output=True,
                          text=True, env=env_display, timeout=60)
    assert done.returncode == 0
    assert f"rerun {out / 'plan.rrd'}" in done.stdout
    bad = run_cli("review", out / "plan.json")
    assert bad.returncode == 2 and "not a Rerun recording" in bad.stderr


def test_review_with_a_display_variable_but_no_server_prints_the_command(demo):
    out, _ = demo
    number = next(n for n in range(90, 200) if not os.path.exists(f"/tmp/.X11-unix/X{n}"))
    env = {k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"} | {"DISPLAY": f":{number}"}
    done = subprocess.run([sys.executable, "-m", "glidermission", "review", str(out)], capture_output=True,
                          text=True, env=env, timeout=60)
    assert done.returncode == 0 and "opened" not in done.stdout
    assert "no display server answers" in done.stdout and f"rerun {out / 'plan.rrd'}" in done.stdout


def test_every_file_of_a_plan_folder_is_declared_by_exactly_one_output_format(tmp_path):
    from glidermission.usecases.outputs import ALL, DEFAULT, REGISTRY

    out = tmp_path / "all"
    ran = run_cli("plan", "--formats", ",".join(ALL), "--out", out)
    assert ran.returncode == 0, ran.stderr
    written = sorted(p.name for p in out.iterdir())
    for name in written:
        owners = [f.name for f in REGISTRY.values() if f.writes(name)]
        assert len(owners) == 1, (name, owners)
    for f in REGISTRY.values():  # and every format wrote something
        assert any(f.writes(name) for name in written), f.name
    assert set(DEFAULT) == {"json", "geojson", "waypoints", "plan", "mcap", "rrd"}
    help_text = run_cli("plan", "--help").stdout
    assert all(name in help_text for name in ALL)
