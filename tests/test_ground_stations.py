"""Real ground stations against the vehicle this project ships: MAVSDK (its native binding, in process) uploads
mission.plan, starts it the way MAVSDK starts a mission and follows it to the end; MAVProxy loads and lists a
mission file; a raw pymavlink link checks what the vehicle says before and during a flight against the format."""

from __future__ import annotations

import json
import subprocess
import time

import linkkit
import numpy as np
import pytest
from conftest import make_grid, run_cli
from pyproj import Geod

GEOD = Geod(ellps="WGS84")


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    out = tmp_path_factory.mktemp("gcs") / "out"
    result = run_cli("plan", "--out", out, "--formats", "json,plan,waypoints")
    assert result.returncode == 0, result.stderr
    return out, json.loads((out / "plan.json").read_text())


def test_mavsdk_uploads_starts_and_follows_a_mission_to_its_end(planned):
    import mavsdk
    from mavsdk.plugins.mission_raw import MissionRaw

    out, doc = planned
    port = linkkit.free_port()
    log = out.parent / "mavsdk-vehicle.mcap"
    proc = linkkit.start_vehicle_process(port, "--plan", str(out), "--speedup", "100000", "--log", str(log))
    system = None
    try:
        sdk = mavsdk.Mavsdk(mavsdk.Configuration.create_with_component_type(mavsdk.ComponentType.GROUND_STATION))
        assert sdk.add_any_connection(f"udpout://127.0.0.1:{port}") == mavsdk.ConnectionResult.SUCCESS
        system = sdk.first_autopilot(10.0)
        assert system is not None
        mission = MissionRaw(system)
        wpl = mission.import_mission_planner_mission(str(out / "mission.waypoints")).mission_items
        rows = (out / "mission.waypoints").read_text().splitlines()[1:]
        home = [(round(float(r.split("\t")[8]) * 1e7), round(float(r.split("\t")[9]) * 1e7)) for r in rows[:1]]
        assert len(wpl) == len(rows) and sum((w.x, w.y) == home[0] and w.z == 0 for w in wpl) == 1
        items = mission.import_qgroundcontrol_mission(str(out / "mission.plan")).mission_items
        cycles = doc["summary"]["cycles"]
        waypoints = [it for it in items if it.command == 16]
        assert len(waypoints) == 2 * cycles  # home is the vehicle's own, never doubled
        mission.upload_mission(items)
        back = mission.download_mission()
        assert [(b.command, b.frame, b.x, b.y) for b in back] == [(i.command, i.frame, i.x, i.y) for i in items]
        mission.start_mission()  # MAVSDK's way: the mission flight mode
        seen, deadline = [], time.monotonic() + 120
        while time.monotonic() < deadline and not mission.is_mission_finished():
            seen.append(mission.mission_progress().current)
            time.sleep(0.05)
        assert mission.is_mission_finished(), seen[-5:]
        flown = [c for c in seen if c >= 0]
        assert len(set(flown)) > 3 and max(flown) >= len(items) - 2  # followed to the last cycle (then: finished)
    finally:
        del system
        console = linkkit.stop(proc)
    assert f"mission started: {cycles} glide cycles" in console and "mission complete" in console
    from mcap.reader import make_reader

    with open(log, "rb") as f:  # the surfacings the vehicle really made, from its own log
        fixes = sum(c.topic == "/vehicle/fixes" for _, c, _ in make_reader(f).iter_messages())
    assert fixes == cycles


def test_mavproxy_loads_and_lists_a_mission_in_the_frames_of_the_file(planned, tmp_path, mavproxy):
    out, _ = planned
    port = linkkit.free_port()
    proc = linkkit.start_vehicle_process(port)
    listed = tmp_path / "listed.waypoints"
    try:
        station = subprocess.Popen([*mavproxy.argv, f"--master=udpout:127.0.0.1:{port}", "--target-system=1",
                                    "--target-component=1", "--no-state", "--default-modules=wp",
                                    f"--cmd=wp load {out / 'mission.waypoints'}"],
                                   stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                   cwd=tmp_path, env=mavproxy.env)
        deadline, said = time.monotonic() + 40, []
        while time.monotonic() < deadline:
            line = station.stdout.readline()
            said.append(line)
            if "TYPE_MISSION: ACCEPTED" in line or not line:
                break
        station.stdin.write(f"wp list\nwp save {listed}\n")
        station.stdin.flush()
        while time.monotonic() < deadline and not listed.exists():
            time.sleep(0.2)
        time.sleep(1.0)
        station.kill()
        station.wait()
    finally:
        linkkit.stop(proc)
    assert listed.exists(), "".join(said)
    sent = [line.split("\t") for line in (out / "mission.waypoints").read_text().splitlines()[1:]]
    back = [line.split("\t") for line in listed.read_text().splitlines()[1:]]
    assert len(back) == len(sent)
    assert [b[2:4] for b in back[1:]] == [s[2:4] for s in sent[1:]]  # frame and command as the file says
    assert np.allclose([float(b[8]) for b in back[1:]], [float(s[8]) for s in sent[1:]], atol=1e-7)


def raw(port: int):
    from pymavlink import mavutil

    link = linkkit.raw_link(port, 250)
    link.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
    return link


def test_before_its_mission_the_vehicle_shows_where_it_is_and_how_it_is(planned):
    out, doc = planned
    port = linkkit.free_port()
    proc = linkkit.start_vehicle_process(port, "--plan", str(out))
    try:
        link = raw(port)
        got, deadline = {}, time.monotonic() + 10
        wanted = {"HEARTBEAT", "GLOBAL_POSITION_INT", "SYS_STATUS", "BATTERY_STATUS", "ATTITUDE", "VFR_HUD"}
        while time.monotonic() < deadline and not wanted <= set(got):
            msg = link.recv_match(type=list(wanted), blocking=True, timeout=1)
            if msg is not None and msg.get_srcSystem() == 1:
                got[msg.get_type()] = msg
        link.close()
    finally:
        linkkit.stop(proc)
    assert wanted <= set(got), sorted(got)
    beat = got["HEARTBEAT"]
    assert beat.type == 12 and beat.autopilot == 0 and beat.base_mode & 1  # a submarine, generic, custom modes
    assert (beat.custom_mode >> 16) & 0xFF == 4 and (beat.custom_mode >> 24) & 0xFF == 1  # AUTO, READY
    start = doc["waypoints"][0]
    p = got["GLOBAL_POSITION_INT"]
    assert GEOD.inv(p.lon / 1e7, p.lat / 1e7, start["lon"], start["lat"])[2] < 1.0  # at the plan's start
    assert 0 < got["SYS_STATUS"].battery_remaining <= 100 and got["BATTERY_STATUS"].battery_remaining > 0


def test_a_long_statustext_comes_whole_in_mavlink2_chunks():
    from pymavlink import mavutil

    world = linkkit_world()
    port = linkkit.free_port()
    with linkkit.vehicle_thread(world, port, seconds=20):
        link = raw(port)
        link.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_DO_SET_MODE, 0,
                                   mavutil.mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 1, 0, 0, 0, 0, 0)
        ack, chunks, deadline = None, {}, time.monotonic() + 10
        while time.monotonic() < deadline and (ack is None or not chunks or len(chunks[max(chunks)][-1]) == 50):
            msg = link.recv_match(type=["COMMAND_ACK", "STATUSTEXT"], blocking=True, timeout=1)
            if msg is None or msg.get_srcSystem() != 1:
                continue
            if msg.get_type() == "COMMAND_ACK":
                ack = msg
            elif msg.id:
                chunks.setdefault(msg.id, []).append(msg.text.rstrip("\x00"))  # in order on one link
        link.close()
    assert ack is not None and ack.result == mavutil.mavlink.MAV_RESULT_DENIED
    whole = "".join(chunks[max(chunks)])
    assert len(whole) > 50 and whole.startswith("no such mode") and whole.endswith("mission and hold")


def whole(parts: dict, msg) -> str | None:
    """STATUSTEXT as MAVLink 2 chunks it: texts of one id, in chunk_seq order, until one shorter than 50 bytes."""
    text = msg.text.rstrip("\x00")
    if not msg.id:
        return text
    parts.setdefault(msg.id, {})[msg.chunk_seq] = text
    if len(text.encode()) == 50:
        return None
    chunks = parts.pop(msg.id)
    return "".join(chunks[k] for k in sorted(chunks))


def linkkit_world():
    shape = (20, 20)
    return make_grid(np.zeros(shape), np.zeros(shape), np.full(shape, 200.0))


def test_only_waypoints_really_reached_are_reported_reached(planned, tmp_path):
    """Open loop in stronger currents than planned, the vehicle comes up off its waypoints: every
    MISSION_ITEM_REACHED it sends has its last surface fix within half a cell of that item's position."""
    import xarray as xr
    from pymavlink import mavwp

    from glidermission.export.mission_files import read_mission_file
    from glidermission.link.client import GroundStation

    out, _ = planned
    with xr.open_dataset(out / "grid.nc") as grid:  # the plan's sea with twice its currents, written by xarray
        stronger, cell = grid.load(), float(grid.attrs["cell_size_m"])
    stronger["u"], stronger["v"] = 2.0 * stronger["u"], 2.0 * stronger["v"]
    stronger.to_netcdf(tmp_path / "stronger.nc")
    port = linkkit.free_port()
    proc = linkkit.start_vehicle_process(port, "--grid", str(tmp_path / "stronger.nc"), "--mode", "open-loop",
                                         "--speedup", "100000")
    loader = mavwp.MAVWPLoader()
    loader.load(str(out / "mission.waypoints"))
    items = [loader.wp(i) for i in range(loader.count())]
    try:
        gs = GroundStation(f"udpout:127.0.0.1:{port}")
        gs.wait_vehicle()
        gs.upload(read_mission_file(out / "mission.waypoints"))
        gs.start()
        reached, surfaced, fix, parts, deadline = [], 0, None, {}, time.monotonic() + 90
        while time.monotonic() < deadline:
            msg = gs.recv(["GLOBAL_POSITION_INT", "MISSION_ITEM_REACHED", "STATUSTEXT"], 1.0)
            if msg is None:
                continue
            if msg.get_type() == "GLOBAL_POSITION_INT" and msg.relative_alt >= 0:
                fix = (msg.lat / 1e7, msg.lon / 1e7)
            elif msg.get_type() == "MISSION_ITEM_REACHED":
                it = items[msg.seq]
                reached.append(GEOD.inv(fix[1], fix[0], it.y, it.x)[2])
            elif msg.get_type() == "STATUSTEXT":
                text = whole(parts, msg)
                surfaced += text is not None and text.startswith("surfacing ")
                if text is not None and (text.startswith("mission complete") or msg.severity <= 3):
                    break  # done, stopped, or ended by the sea (grounded, beached, off the grid)
        gs.close()
    finally:
        linkkit.stop(proc)
    assert surfaced > 5 and len(reached) < surfaced  # pushed off: not every surfacing reaches its waypoint
    assert all(d <= 0.5 * cell * 1.01 for d in reached), max(reached)
