"""MAVLink on real UDP sockets on 127.0.0.1: our client, our vehicle, MAVProxy, loss, strangers and signing."""

from __future__ import annotations

import hashlib
import json
import math
import random
import socket
import subprocess
import time

import linkkit
import pytest
from conftest import reported, run_cli

from glidermission.export.mission_files import read_waypoints, waypoints_text
from glidermission.link.client import GroundStation, verify
from glidermission.link.items import send_item
from glidermission.ocean.build import load_environment
from glidermission.resources import demo_mission
from glidermission.usecases.spec import load_mission


@pytest.fixture(scope="module")
def world():
    spec = load_mission(demo_mission())
    return load_environment(spec.environment, spec.vehicle.speed_mps, spec.vehicle.min_water_m)


@pytest.fixture(scope="module")
def demo_plan(tmp_path_factory):
    out = tmp_path_factory.mktemp("plan") / "out"
    assert run_cli("plan", "--out", out, "--formats", "json,waypoints,plan").returncode == 0
    return out


@pytest.mark.parametrize("n", [3, 500])
def test_round_trip_through_the_cli(tmp_path, n):
    path = tmp_path / "m.waypoints"
    path.write_text(waypoints_text(linkkit.synthetic_items(n)))
    port = linkkit.free_port()
    proc = linkkit.start_vehicle_process(port)
    try:
        result = run_cli("upload", path, "--to", f"udpout:127.0.0.1:{port}")
    finally:
        linkkit.stop(proc)
    assert result.returncode == 0, result.stderr
    assert f"holds exactly the mission: {n} MAVLink mission items" in result.stdout


def test_planned_mission_uploads_and_reads_back_identical(world, demo_plan):
    port = linkkit.free_port()
    items = read_waypoints(demo_plan / "mission.waypoints")
    with linkkit.vehicle_thread(world, port, seconds=20) as glider:
        gs = GroundStation(f"udpout:127.0.0.1:{port}")
        gs.wait_vehicle()
        gs.upload(items)
        held = gs.download()
        gs.close()
    verify(items, held)
    assert all(a.same_as(b) for a, b in zip(items, glider.mission))


def test_a_lossy_link_still_uploads_200_items(world):
    port = linkkit.free_port()
    items = linkkit.synthetic_items(200)
    with linkkit.vehicle_thread(world, port, seconds=90):
        relay = linkkit.LossyRelay(port)
        try:
            gs = GroundStation(f"udpout:127.0.0.1:{relay.listen}")
            gs.wait_vehicle()
            gs.upload(items)
            verify(items, gs.download())
            gs.close()
        finally:
            relay.close()
    assert relay.stats["dropped"] > 50 and relay.stats["duplicated"] > 5 and relay.stats["reordered"] > 5


def test_our_client_against_an_independent_vehicle():
    port = linkkit.free_port()
    vehicle = linkkit.MinimalVehicle(port)
    items = linkkit.synthetic_items(40)
    try:
        gs = GroundStation(f"udpout:127.0.0.1:{port}")
        gs.wait_vehicle()
        gs.upload(items)
        held = gs.download()
        gs.close()
    finally:
        vehicle.close()
    verify(items, held)
    stored = vehicle.items
    assert len(stored) == 40 and stored[5].frame == 6 and stored[5].x == round(items[5].lat * 1e7)


@pytest.mark.parametrize("passphrase", [None, "our-secret"])
def test_mavproxy_uploads_our_mission_to_our_vehicle(world, demo_plan, tmp_path, passphrase, mavproxy):
    """The README's MAVProxy recipe, word for word (its passphrase has no space: `signing key` takes one word)."""
    port = linkkit.free_port()
    key = None if passphrase is None else hashlib.sha256(passphrase.encode()).digest()
    commands = ([] if passphrase is None else [f"signing key {passphrase}"]) + [
        f"wp load {demo_plan / 'mission.waypoints'}"]
    with linkkit.vehicle_thread(world, port, key=key, seconds=40) as glider:
        proc = subprocess.Popen([*mavproxy.argv, f"--master=udpout:127.0.0.1:{port}", "--target-system=1",
                                 "--target-component=1", "--no-state", "--non-interactive",
                                 "--default-modules=wp,signing", f"--cmd={'; '.join(commands)}"],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=tmp_path,
                                env=mavproxy.env)
        output = []
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            line = proc.stdout.readline()
            output.append(line)
            if "Got MISSION_ACK: TYPE_MISSION: ACCEPTED" in line or not line:
                break
        proc.kill()
        proc.wait()
    assert any("ACCEPTED" in line for line in output), "".join(output)
    verify(read_waypoints(demo_plan / "mission.waypoints"), glider.mission)


def test_an_abandoned_upload_leaves_the_old_mission(world):
    port = linkkit.free_port()
    old = linkkit.synthetic_items(10)
    with linkkit.vehicle_thread(world, port, seconds=30) as glider:
        gs = GroundStation(f"udpout:127.0.0.1:{port}")
        gs.wait_vehicle()
        gs.upload(old)
        quitter = linkkit.raw_link(port, 200)
        quitter.mav.mission_count_send(1, 1, 20, 0)
        new = linkkit.synthetic_items(20, lat0=10.0)
        for _ in range(10):  # answer half of the requests, then walk away
            msg = quitter.recv_match(type="MISSION_REQUEST_INT", blocking=True, timeout=3)
            send_item(quitter.mav, (1, 1), new[msg.seq])
        assert glider.server.upload is not None
        cancelled = quitter.recv_match(type="MISSION_ACK", blocking=True, timeout=10)
        assert cancelled is not None and cancelled.type == 15  # OPERATION_CANCELLED after the retries
        verify(old, gs.download())
        gs.close()
        quitter.close()


def test_a_second_uploader_is_denied(world):
    port = linkkit.free_port()
    with linkkit.vehicle_thread(world, port, seconds=20):
        first = linkkit.raw_link(port, 201)
        second = linkkit.raw_link(port, 202)
        first.mav.mission_count_send(1, 1, 5, 0)
        assert first.recv_match(type="MISSION_REQUEST_INT", blocking=True, timeout=3) is not None
        second.mav.mission_count_send(1, 1, 3, 0)
        ack = second.recv_match(type="MISSION_ACK", blocking=True, timeout=3)
        assert ack is not None and ack.type == 14  # DENIED
        first.close()
        second.close()


def test_a_flood_of_garbage_leaves_the_vehicle_answering(world):
    port = linkkit.free_port()
    rng = random.Random(7)
    with linkkit.vehicle_thread(world, port, seconds=40) as glider:
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        mav = linkkit.mavutil.mavlink.MAVLink(None, srcSystem=77, srcComponent=1)
        good = mav.mission_count_encode(99, 1, 3, 0).pack(mav)  # for another system, should any survive
        sent = 0
        while sent < 30_000:  # a count, not a duration: the same flood on a fast or a busy machine
            kind = rng.random()
            if kind < 0.4:
                data = bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 300)))
            elif kind < 0.7:
                data = bytearray(good)
                data[rng.randrange(len(data))] ^= 0xFF  # a flipped byte: bad CRC
                data = bytes(data)
            elif kind < 0.85:
                data = good[: rng.randint(1, len(good) - 1)]  # truncated
            else:
                data = b"\xfd" + bytes([rng.randint(0, 255)]) + bytes(rng.getrandbits(8) for _ in range(40))
            sock.sendto(data, ("127.0.0.1", port))
            sent += 1
            if sent % 200 == 0:
                time.sleep(0.01)
        sock.close()
        gs = GroundStation(f"udpout:127.0.0.1:{port}")
        gs.wait_vehicle(timeout=5)  # still answering heartbeats
        items = linkkit.synthetic_items(12)
        gs.upload(items)
        verify(items, gs.download())
        gs.close()
        assert glider.conn is not None
    assert sent > 1000


def test_signing_rejects_strangers_and_admits_the_key(world, tmp_path):
    port = linkkit.free_port()
    key = hashlib.sha256(b"correct horse").digest()
    path = tmp_path / "m.waypoints"
    items = linkkit.synthetic_items(8)
    path.write_text(waypoints_text(items))
    with linkkit.vehicle_thread(world, port, key=key, seconds=60) as glider:
        unsigned = run_cli("upload", path, "--to", f"udpout:127.0.0.1:{port}", "--timeout", "3")
        assert unsigned.returncode == 2
        assert "sign" in unsigned.stderr and len(reported(unsigned.stderr)) == 1
        wrong = run_cli("upload", path, "--to", f"udpout:127.0.0.1:{port}", "--signing-passphrase", "wrong",
                        "--timeout", "3")
        assert wrong.returncode == 2
        signed = run_cli("upload", path, "--to", f"udpout:127.0.0.1:{port}", "--signing-passphrase",
                         "correct horse")
        assert signed.returncode == 0, signed.stderr
        assert glider.rejected > 0
    verify(items, glider.mission)


def test_a_mission_that_fails_in_flight_exits_1(world, tmp_path):
    path = tmp_path / "away.waypoints"  # glides north-east off the demo grid
    path.write_text(waypoints_text(linkkit.synthetic_items(40, lat0=25.45, lon0=124.65)))
    port = linkkit.free_port()
    with linkkit.vehicle_thread(world, port, seconds=60, speedup=1e6):
        result = run_cli("upload", path, "--to", f"udpout:127.0.0.1:{port}", "--monitor", "--record",
                         tmp_path / "t.mcap", timeout=60)
    assert result.returncode == 1, (result.stdout, result.stderr)
    assert "the mission failed: mission stopped" in result.stderr and "Traceback" not in result.stderr


def test_upload_refuses_a_malformed_mission_file(tmp_path):
    bad = tmp_path / "bad.waypoints"
    bad.write_text("QGC WPL 110\n0\t1\t3\t16\t0\t0\n")
    result = run_cli("upload", bad, "--to", "udpout:127.0.0.1:9")
    assert result.returncode == 2 and "bad.waypoints:2" in result.stderr and "12" in result.stderr


def test_start_and_monitor_fly_the_mission(demo_plan, tmp_path):
    port = linkkit.free_port()
    proc = linkkit.start_vehicle_process(port, "--speedup", "100000", "--log", str(tmp_path / "vehicle.mcap"))
    try:
        result = run_cli("upload", demo_plan, "--to", f"udpout:127.0.0.1:{port}", "--monitor", "--record",
                         tmp_path / "telemetry.mcap", timeout=120)
    finally:
        console = linkkit.stop(proc)
    for said in ("mission of", "items accepted", "mission started:", "glide cycles, closed-loop", "mission complete"):
        assert said in console, console  # the vehicle's console tells what happened to its missions
    assert result.returncode == 0, result.stderr
    cycles = len(json.loads((demo_plan / "plan.json").read_text())["waypoints"]) - 1
    lines = result.stdout.splitlines()  # stdout is a pipe here: every line must still come
    assert f"recording telemetry to {tmp_path / 'telemetry.mcap'}" in lines[2]
    assert [line.split("]")[0] for line in lines if "] surfaced: reached item" in line] == \
        [f"  [{k}/{cycles}" for k in range(1, cycles + 1)]
    assert sum(f"vehicle: surfacing {k}/{cycles}," in result.stdout for k in range(1, cycles + 1)) == cycles
    assert f"[{cycles}/{cycles}] vehicle: mission complete" in result.stdout
    from mcap.reader import make_reader

    with open(tmp_path / "telemetry.mcap", "rb") as f:
        messages = [(c.topic, json.loads(m.data)) for _, c, m in make_reader(f).iter_messages()]
    depths = [m["altitude"] for t, m in messages if t == "/vehicle/position"]
    assert min(depths) < -100 and max(depths) == 0.0  # diving reports depth, surfacing reports a fix
    plan = json.loads((demo_plan / "plan.json").read_text())
    surfaced = sum(1 for t, m in messages if t == "/vehicle/status" and m["message"].startswith("surfacing "))
    assert len(plan["waypoints"]) - 1 <= surfaced <= len(plan["waypoints"]) + 5
    assert math.isfinite(depths[-1])
    with open(tmp_path / "vehicle.mcap", "rb") as f:
        assert any(c.topic == "/vehicle/fixes" for _, c, _ in make_reader(f).iter_messages())


def test_deprecated_mission_item_float_upload_and_clear(world):
    port = linkkit.free_port()
    items = linkkit.synthetic_items(6)
    with linkkit.vehicle_thread(world, port, seconds=20) as glider:
        link = linkkit.raw_link(port, 210)
        link.mav.mission_count_send(1, 1, len(items), 0)
        while True:
            msg = link.recv_match(type=["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"], blocking=True,
                                  timeout=3)
            assert msg is not None
            if msg.get_type() == "MISSION_ACK":
                assert msg.type == 0
                break
            it = items[msg.seq]
            link.mav.mission_item_send(1, 1, it.seq, it.frame, it.command, it.current, it.autocontinue, *it.params,
                                       it.lat, it.lon, it.alt, 0)  # float degrees, frame 3
        # MISSION_ITEM carries float32 degrees: about 1e-6° is all it can hold
        assert len(glider.mission) == len(items)
        assert all(a.same_as(b, degrees=5e-6) for a, b in zip(items, glider.mission))
        link.mav.mission_request_send(1, 1, 2, 0)  # the deprecated request gets the float item back
        back = link.recv_match(type="MISSION_ITEM", blocking=True, timeout=3)
        assert back is not None and back.x == pytest.approx(items[2].lat, abs=1e-6)
        link.mav.mission_clear_all_send(1, 1, 0)
        ack = link.recv_match(type="MISSION_ACK", blocking=True, timeout=3)
        assert ack is not None and ack.type == 0 and glider.mission == []
        link.close()


def test_a_cut_off_frame_does_not_swallow_the_next_datagram(world):
    port = linkkit.free_port()
    with linkkit.vehicle_thread(world, port, seconds=20):
        link = linkkit.raw_link(port, 211)
        # a frame header claiming a 255-byte payload, alone in its datagram, then a good frame in the next
        link.write(b"\xfd\xff\x00\x00\x00\xd3\xbe\x00\x00\x00")
        link.mav.mission_count_send(1, 1, 4, 0)
        request = link.recv_match(type="MISSION_REQUEST_INT", blocking=True, timeout=1.0)
        assert request is not None and request.seq == 0
        link.close()


def test_the_pymavlink_adapter_supports_the_installed_pymavlink_and_finds_what_it_patches():
    from glidermission.link import pymavlink_adapter as adapter

    low, high = adapter.SUPPORTED
    assert low <= adapter.version() < high, f"pymavlink {adapter.version()} is outside {adapter.SUPPORTED}"
    mu = adapter.mavutil()
    conn = mu.mavlink_connection("udpin:127.0.0.1:0", source_system=1, source_component=1, dialect="common")
    try:
        mav = conn.mav
        for name in ("buf", "buf_index", "expected_length", "check_signature", "mav_sign_unpacker", "parse_char"):
            assert hasattr(mav, name), name
        dialect = __import__("sys").modules[type(mav).__module__]
        assert hasattr(dialect, "HEADER_LEN_V1") and dialect.WIRE_PROTOCOL_VERSION == "2.0"  # MAVLink 2 chosen
        frame = mav.heartbeat_encode(6, 8, 0, 0, 4).pack(mav)
        assert mav.parse_char(frame[:5]) is None  # half a frame waits in the parser ...
        adapter.reset_parser(mav)
        assert mav.parse_char(frame).get_type() == "HEARTBEAT"  # ... and is forgotten: the next frame parses
    finally:
        conn.close()
