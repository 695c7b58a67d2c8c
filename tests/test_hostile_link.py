"""Hostile and broken peers against our vehicle and our station, on 127.0.0.1 with raw pymavlink."""

from __future__ import annotations

import time

import linkkit
import pytest
from conftest import reported

from glidermission.export.mavlink_items import MissionItem
from glidermission.ocean.build import load_environment
from glidermission.resources import demo_mission
from glidermission.usecases.spec import load_mission

ML = linkkit.mavutil.mavlink


@pytest.fixture(scope="module")
def world():
    spec = load_mission(demo_mission())
    return load_environment(spec.environment, spec.vehicle.speed_mps, spec.vehicle.min_water_m)


def still_answering(conn, seconds: float = 2.5) -> bool:
    """Heartbeats keep coming for `seconds`."""
    end, beats = time.monotonic() + seconds, 0
    while time.monotonic() < end:
        if conn.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5) is not None:
            beats += 1
    return beats >= 2


def start(conn):
    conn.mav.command_long_send(1, 1, ML.MAV_CMD_MISSION_START, 0, 0, 0, 0, 0, 0, 0, 0)
    return conn.recv_match(type="COMMAND_ACK", blocking=True, timeout=5)


def statuses(conn, seconds: float, until: str | None = None) -> list[str]:
    """The vehicle's texts for `seconds`, or until one contains `until` (on a busy machine the vehicle's thread
    may take its time)."""
    end, out = time.monotonic() + seconds, []
    while time.monotonic() < end and not (until and any(until in t for t in out)):
        msg = conn.recv_match(type="STATUSTEXT", blocking=True, timeout=0.2)
        if msg is not None:
            out.append(msg.text)
    return out


def unflyable(kind: str) -> list[MissionItem]:
    items = linkkit.synthetic_items(3)  # home, speed, one dive
    if kind == "no surfacing after the dive":
        return items
    for k in range(3):  # plain surface waypoints after it: no glide ratio to infer
        items.append(MissionItem(len(items), 16, 3, (0.0, 0.0, 0.0, float("nan")), 22.02 + 0.01 * k,
                                 123.02 + 0.01 * k, 0.0))
    return items


@pytest.mark.parametrize("kind", ["no surfacing after the dive", "surface waypoints only after the dive"])
def test_a_mission_that_cannot_be_flown_is_refused_and_the_vehicle_stays_up(world, kind):
    port = linkkit.free_port()
    with linkkit.vehicle_thread(world, port, seconds=30) as glider:
        peer = linkkit.raw_link(port, 210)
        ack = linkkit.upload_raw(peer, unflyable(kind))
        assert ack is not None
        if ack.type == ML.MAV_MISSION_ACCEPTED:  # else refused at upload, with its reason
            answer = start(peer)
            assert answer is not None and answer.result == ML.MAV_RESULT_DENIED
        assert still_answering(peer)
        assert glider.errors == 0 and glider.flight is None
        peer.close()


@pytest.mark.parametrize("how", ["clear all", "count 0"])
def test_clearing_the_mission_in_flight_stops_the_flight_cleanly(world, how):
    port = linkkit.free_port()
    with linkkit.vehicle_thread(world, port, seconds=40, speedup=3000.0) as glider:
        peer = linkkit.raw_link(port, 211)
        ack = linkkit.upload_raw(peer, linkkit.synthetic_items(12))
        assert ack is not None and ack.type == ML.MAV_MISSION_ACCEPTED
        answer = start(peer)
        assert answer is not None and answer.result == ML.MAV_RESULT_ACCEPTED
        if how == "clear all":
            peer.mav.mission_clear_all_send(1, 1, 0)
        else:
            peer.mav.mission_count_send(1, 1, 0, 0)
        texts = statuses(peer, 15.0, until="cleared in flight")
        assert any("cleared in flight" in t for t in texts), texts
        assert still_answering(peer)
        assert glider.errors == 0 and glider.flight.done
        peer.close()


def forged(system: int, component: int, key: bytes, timestamp: int, link: int = 0) -> bytes:
    """A heartbeat signed with `key` (the wrong one) at `timestamp` (10 µs units since 2015)."""
    mav = ML.MAVLink(None, srcSystem=system, srcComponent=component)
    mav.signing.secret_key = key
    mav.signing.sign_outgoing = True
    mav.signing.link_id = link
    mav.signing.timestamp = timestamp
    return mav.heartbeat_encode(6, 8, 0, 0, 0).pack(mav)


@pytest.mark.parametrize("key_of_forger", [b"\x00" * 32, "garbage"])
def test_a_forged_future_timestamp_does_not_lock_the_station_out(world, tmp_path, key_of_forger):
    import hashlib
    import socket

    from conftest import run_cli

    from glidermission.export.mission_files import waypoints_text
    from glidermission.link.client import verify

    port = linkkit.free_port()
    key = hashlib.sha256(b"correct horse").digest()
    path = tmp_path / "m.waypoints"
    items = linkkit.synthetic_items(8)
    path.write_text(waypoints_text(items))
    far = int((time.time() - 1420070400 + 10 * 365 * 86400) * 1e5)  # ten years ahead
    with linkkit.vehicle_thread(world, port, key=key, seconds=60) as glider:
        frame = forged(255, 190, b"\x01" * 32 if key_of_forger == "garbage" else key_of_forger, far)
        if key_of_forger == "garbage":
            frame = frame[:-6] + bytes(6)  # the signature itself zeroed
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
            for _ in range(5):
                sock.sendto(frame, ("127.0.0.1", port))
        time.sleep(0.3)
        signed = run_cli("upload", path, "--to", f"udpout:127.0.0.1:{port}", "--signing-passphrase",
                         "correct horse", "--timeout", "5")
        assert signed.returncode == 0, signed.stderr
        assert glider.rejected >= 5
    verify(items, glider.mission)


def test_a_second_vehicle_cannot_take_the_port(world):
    import socket

    from conftest import run_cli

    port = linkkit.free_port()
    with linkkit.vehicle_thread(world, port, seconds=30) as glider:
        second = run_cli("vehicle", "--listen", f"udpin:127.0.0.1:{port}", timeout=60)
        assert second.returncode == 2
        lines = reported(second.stderr)
        assert len(lines) == 1 and "another vehicle" in lines[0] and "Traceback" not in second.stderr
        hijacker = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)  # a foreign program asking to share it
        hijacker.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        with pytest.raises(OSError):
            hijacker.bind(("127.0.0.1", port))
        hijacker.close()
        peer = linkkit.raw_link(port, 212)
        assert still_answering(peer) and glider.errors == 0
        peer.close()


# a MAVLink 2 frame of an id the dialect lacks: pymavlink passes it on without checking its CRC or signature
UNKNOWN_ID = bytes([0xFD, 1, 0, 0, 0, 99, 1, 0xBE, 0, 0, 0x42, 0, 0])


def test_strangers_get_no_replies_and_the_peer_table_stays_bounded(world, monkeypatch):
    import socket

    from glidermission.link.peers import Peers

    monkeypatch.setattr(Peers, "IDLE_S", 2.0)
    port = linkkit.free_port()
    with linkkit.vehicle_thread(world, port, seconds=40) as glider:
        station = linkkit.raw_link(port, 213)
        strangers = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(40)]
        mav = ML.MAVLink(None, srcSystem=99, srcComponent=1)
        frame = mav.mission_request_list_encode(1, 1, 0).pack(mav)
        for k, s in enumerate(strangers):
            s.bind(("127.0.0.1", 0))
            s.setblocking(False)
            s.sendto([frame, b"\x00", UNKNOWN_ID][k % 3], ("127.0.0.1", port))
        for _ in range(3):  # the station keeps talking
            station.mav.heartbeat_send(6, 8, 0, 0, 0)
            time.sleep(0.5)
        assert len(glider.peers.seen) <= Peers.MAX
        assert still_answering(station)
        for k, s in enumerate(strangers):
            got = []
            try:
                while True:
                    got.append(s.recv(65535))
            except BlockingIOError:
                pass
            if k % 3:
                assert got == [], "a sender of garbage got replies"
            s.close()
        time.sleep(Peers.IDLE_S + 1.0)  # the station falls silent: it is forgotten
        assert station.port.getsockname() not in glider.conn.clients
        assert len(glider.peers.seen) == 0
        station.close()


def with_item(items: list[MissionItem], k: int, **change) -> list[MissionItem]:
    from dataclasses import replace

    return [replace(it, **change) if it.seq == k else it for it in items]


SPEED = 1  # the DO_CHANGE_SPEED item of synthetic_items


@pytest.mark.parametrize("k, change, result", [
    (2, {"command": 999}, ML.MAV_MISSION_UNSUPPORTED),
    (2, {"frame": 7}, ML.MAV_MISSION_UNSUPPORTED_FRAME),
    (SPEED, {"params": (0.0, -0.3, -1.0, 0.0)}, ML.MAV_MISSION_INVALID_PARAM2),
    (SPEED, {"params": (0.0, float("inf"), -1.0, 0.0)}, ML.MAV_MISSION_INVALID_PARAM2),
    (SPEED, {"params": (0.0, 1e-6, -1.0, 0.0)}, ML.MAV_MISSION_INVALID_PARAM2),  # would fly nowhere, never end
    (SPEED, {"params": (0.0, 40.0, -1.0, 0.0)}, ML.MAV_MISSION_INVALID_PARAM2),
    (2, {"command": 19, "params": (-5.0, 0.0, 0.0, 0.0)}, ML.MAV_MISSION_INVALID_PARAM1),  # LOITER_TIME
    (2, {"command": 19, "params": (1e9, 0.0, 0.0, 0.0)}, ML.MAV_MISSION_INVALID_PARAM1),
    (2, {"params": (0.0, 0.0, 0.0, 1e4)}, ML.MAV_MISSION_INVALID_PARAM4),  # a heading of 10 000°
    (2, {"alt": 1e30}, ML.MAV_MISSION_INVALID_PARAM7),
    (2, {"alt": -1e30}, ML.MAV_MISSION_INVALID_PARAM7),
    (3, {"params": (float("inf"), 0.0, 0.0, 0.0)}, ML.MAV_MISSION_INVALID),
])
def test_items_out_of_range_are_refused_with_the_precise_result(world, k, change, result):
    port = linkkit.free_port()
    with linkkit.vehicle_thread(world, port, seconds=30) as glider:
        peer = linkkit.raw_link(port, 214)
        good = linkkit.synthetic_items(6)
        assert linkkit.upload_raw(peer, good).type == ML.MAV_MISSION_ACCEPTED
        ack = linkkit.upload_raw(peer, with_item(linkkit.synthetic_items(8, lat0=10.0), k, **change))
        assert ack is not None and ack.type == result
        assert [it.lat for it in glider.mission] == pytest.approx([it.lat for it in good], abs=1e-7)
        peer.close()


def test_a_clear_for_another_component_is_not_ours(world):
    port = linkkit.free_port()
    with linkkit.vehicle_thread(world, port, seconds=30) as glider:
        peer = linkkit.raw_link(port, 215)
        assert linkkit.upload_raw(peer, linkkit.synthetic_items(6)).type == ML.MAV_MISSION_ACCEPTED
        peer.mav.mission_clear_all_send(1, 99, 0)
        peer.mav.mission_count_send(1, 99, 0, 0)
        assert peer.recv_match(type="MISSION_ACK", blocking=True, timeout=1.0) is None
        assert len(glider.mission) == 6
        peer.close()


def test_an_uploader_that_never_sends_an_item_releases_the_slot(world):
    from glidermission.link.protocol import STALL_TIMEOUT

    port = linkkit.free_port()
    with linkkit.vehicle_thread(world, port, seconds=60) as glider:
        squatter = linkkit.raw_link(port, 216)
        station = linkkit.raw_link(port, 217)
        items = linkkit.synthetic_items(6)
        end = time.monotonic() + STALL_TIMEOUT + 6.0
        accepted = None
        next_count = 0.0
        while time.monotonic() < end and accepted is None:
            if time.monotonic() >= next_count:
                squatter.mav.mission_count_send(1, 1, 5, 0)  # again and again, and never an item
                next_count = time.monotonic() + 0.5
            ack = linkkit.upload_raw(station, items, timeout=1.0)
            if ack is not None and ack.type == ML.MAV_MISSION_ACCEPTED:
                accepted = time.monotonic()
        assert accepted is not None, "the station was DENIED for good"
        assert len(glider.mission) == 6
        squatter.close()
        station.close()


@pytest.mark.parametrize("line, says", [
    ("1\t0\t3\t16\t0\t0\t0\t0\tnan\t123.0\t0\t1", "finite"),
    ("1\t0\t3\t16\t0\t0\t0\t0\t1e300\t123.0\t0\t1", "latitude"),
    ("1\t0\t3\t70000\t0\t0\t0\t0\t22.0\t123.0\t0\t1", "65535"),
    ("1\t0\t3\t16\t0\t0\t0\t0\t22.0\t123.0\t-1e30\t1", "altitude"),
])
def test_upload_refuses_a_waypoints_file_with_values_no_vehicle_holds(tmp_path, line, says):
    from conftest import invoke

    path = tmp_path / "bad.waypoints"
    path.write_text("QGC WPL 110\n0\t1\t3\t16\t0\t0\t0\t0\t22.0\t123.0\t0\t1\n" + line + "\n")
    ran = invoke("upload", path, "--to", "udpout:127.0.0.1:9")
    assert ran.escaped is None and ran.returncode == 2
    lines = (ran.stderr or ran.stdout).strip().splitlines()
    assert len(lines) == 1 and "bad.waypoints:3" in lines[0] and says in lines[0], lines


def test_upload_refuses_more_items_than_mavlink_counts(tmp_path):
    from conftest import invoke

    path = tmp_path / "long.waypoints"
    row = "\t0\t3\t16\t0\t0\t0\t0\t22.0\t123.0\t0\t1\n"
    path.write_text("QGC WPL 110\n" + "".join(f"{k}{row}" for k in range(65_537)))
    ran = invoke("upload", path, "--to", "udpout:127.0.0.1:9")
    assert ran.escaped is None and ran.returncode == 2
    assert "65535" in (ran.stderr or ran.stdout)


@pytest.mark.parametrize("mode", ["item 0 forever", "cycles", "early acks", "claims 65535 on read-back"])
def test_upload_ends_in_one_line_against_a_vehicle_that_never_finishes(tmp_path, mode):
    from conftest import run_cli

    from glidermission.export.mission_files import waypoints_text

    port = linkkit.free_port()
    path = tmp_path / "m.waypoints"
    path.write_text(waypoints_text(linkkit.synthetic_items(10)))
    vehicle = linkkit.HostileVehicle(port, mode)
    try:
        began = time.monotonic()
        result = run_cli("upload", path, "--to", f"udpout:127.0.0.1:{port}", "--deadline", "4", timeout=60)
        took = time.monotonic() - began
    finally:
        vehicle.close()
    assert result.returncode == 2, result.stdout + result.stderr
    lines = reported(result.stderr)
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert took < 30  # the deadline (4 s) or the protocol's retries (9 s) ended it, not the test's timeout
    if mode == "claims 65535 on read-back":
        assert "65535" in lines[0]


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGINT"])
def test_a_stopped_monitor_leaves_a_finished_recording(world, tmp_path, sig):
    import signal
    import subprocess
    import sys

    from mcap.reader import make_reader

    from glidermission.export.mission_files import waypoints_text

    port = linkkit.free_port()
    path = tmp_path / "m.waypoints"
    path.write_text(waypoints_text(linkkit.synthetic_items(12)))
    record = tmp_path / "telemetry.mcap"
    with linkkit.vehicle_thread(world, port, seconds=60, speedup=20.0):  # slow: still flying when stopped
        proc = subprocess.Popen([sys.executable, "-m", "glidermission", "upload", path, "--to",
                                 f"udpout:127.0.0.1:{port}", "--monitor", "--record", record],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            end = time.monotonic() + 30
            while time.monotonic() < end and "mission started" not in (line := proc.stdout.readline()):
                assert line, proc.stderr.read()
            time.sleep(2.0)  # some telemetry recorded
            proc.send_signal(getattr(signal, sig))
            out, err = proc.communicate(timeout=20)
        finally:
            proc.kill()
    assert proc.returncode == 130 and "recorded to" in err and "Traceback" not in err, err
    with open(record, "rb") as f:
        reader = make_reader(f)
        assert reader.get_summary() is not None  # the footer and summary are there
        topics = [c.topic for _, c, _ in reader.iter_messages()]
    assert "/vehicle/position" in topics


def signed_frames(key: bytes) -> bytes:
    """A station's heartbeat and MISSION_REQUEST_LIST, signed now: one datagram an eavesdropper can capture."""
    mav = ML.MAVLink(None, srcSystem=255, srcComponent=190)
    mav.signing.secret_key = key
    mav.signing.sign_outgoing = True
    mav.signing.timestamp = int((time.time() - 1420070400) * 1e5)
    return mav.heartbeat_encode(6, 8, 0, 0, 0).pack(mav) + mav.mission_request_list_encode(1, 1, 0).pack(mav)


def answered(sock, data: bytes, port: int) -> bool:
    """Whether the vehicle answers this datagram with a MISSION_COUNT."""
    sock.sendto(data, ("127.0.0.1", port))
    parser = ML.MAVLink(None)
    parser.robust_parsing = True
    end = time.monotonic() + 1.5
    while time.monotonic() < end:
        try:
            reply = sock.recv(65535)
        except TimeoutError:
            continue
        for msg in parser.parse_buffer(reply) or []:
            if msg.get_type() == "MISSION_COUNT":
                return True
    return False


@pytest.mark.parametrize("with_log", [True, False])
def test_a_frame_captured_before_a_restart_is_not_taken_after_it(world, tmp_path, with_log):
    import hashlib
    import socket

    key = hashlib.sha256(b"correct horse").digest()
    port = linkkit.free_port()
    log = tmp_path / "vehicle.mcap" if with_log else None
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        sock.settimeout(0.2)
        with linkkit.vehicle_thread(world, port, key=key, seconds=20, log_path=log):
            captured = signed_frames(key)
            assert answered(sock, captured, port)  # genuine the first time
            assert not answered(sock, captured, port)  # a replay to the running vehicle
        if with_log:
            assert (tmp_path / "vehicle.mcap.signing.json").is_file()
        with linkkit.vehicle_thread(world, port, key=key, seconds=20, log_path=log) as glider:
            assert not answered(sock, captured, port)  # the same datagram, seconds after the restart
            assert glider.rejected >= 1
            assert answered(sock, signed_frames(key), port)  # a fresh one is taken


def test_a_heartbeat_flood_on_an_unsigned_link_does_not_hide_the_vehicle(world):
    """20 addresses each sending heartbeats twice a second at the station's port, as vehicles (one with the
    vehicle's own system id) and as stations, from before the vehicle is up: the station still finds its vehicle
    and uploads to it."""
    import socket
    import threading

    from glidermission.link.client import GroundStation
    from glidermission.usecases.flying import upload_verified

    port = linkkit.free_port()
    items = linkkit.synthetic_items(20)
    gs = GroundStation(f"udpout:127.0.0.1:{port}")
    gs.conn.mav.heartbeat_send(6, 8, 0, 0, 0)  # it has spoken: its address is known on the network
    station = gs.conn.port.getsockname()
    stop = threading.Event()
    sent = [0]

    def flood():
        senders = []
        for k in range(20):
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.bind(("127.0.0.1", 0))
            mav = ML.MAVLink(None, srcSystem=2 + k if k < 19 else 1, srcComponent=1)
            kind = (12, 0) if k % 2 == 0 else (6, 8)  # a submarine with a generic autopilot, or a station
            senders.append((s, mav.heartbeat_encode(*kind, 0, 0, 4).pack(mav)))
        while not stop.wait(0.5):
            for s, frame in senders:
                s.sendto(frame, station)
                sent[0] += 1
        for s, _ in senders:
            s.close()

    flooder = threading.Thread(target=flood, daemon=True)
    flooder.start()
    try:
        time.sleep(1.0)  # the flood is on before the vehicle is
        with linkkit.vehicle_thread(world, port, seconds=60) as glider:
            gs.wait_vehicle(10)
            upload_verified(gs, items)
        assert gs.target == (1, 1)
        assert [i.command for i in glider.mission] == [i.command for i in items]
    finally:
        stop.set()
        flooder.join(timeout=5)
        gs.close()
    assert sent[0] >= 40  # the flood ran through the whole upload


def test_a_forged_mission_complete_does_not_end_the_monitor(world):
    """While the station follows a flight, another address sends it 'mission complete' (and items reached) in the
    vehicle's name, unsigned: the station follows on to the vehicle's own end of the mission."""
    import socket
    import threading

    from glidermission.link.client import GroundStation
    from glidermission.link.follow import monitor
    from glidermission.usecases.flying import upload_verified

    class Sink:
        def position(self, ns, lat, lon, altitude_m):
            pass

        def status(self, ns, text, warning):
            pass

    port = linkkit.free_port()
    items = linkkit.synthetic_items(12)
    stop = threading.Event()
    with linkkit.vehicle_thread(world, port, seconds=60, speedup=3000.0) as glider:
        gs = GroundStation(f"udpout:127.0.0.1:{port}")
        try:
            gs.wait_vehicle(10)
            upload_verified(gs, items)
            gs.start()
            station = gs.conn.port.getsockname()

            def forge():
                mav = ML.MAVLink(None, srcSystem=1, srcComponent=1)
                frames = [mav.statustext_encode(6, b"mission complete").pack(mav),
                          *(mav.mission_item_reached_encode(k).pack(mav) for k in range(len(items)))]
                with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
                    while not stop.wait(0.05):
                        for frame in frames:
                            s.sendto(frame, station)

            forger = threading.Thread(target=forge, daemon=True)
            forger.start()
            last = monitor(gs, 5, Sink(), lambda done, total, text: None, idle_timeout=30)
        finally:
            stop.set()
            gs.close()
        assert last.startswith("mission complete")
        assert glider.flight is not None and glider.flight.done  # the vehicle's own end, not the forger's


@pytest.mark.parametrize("when, says", [
    ("before the vehicle answers", "interrupted before the upload; the vehicle's mission is as it was"),
    ("during the upload", "interrupted during the upload, which the vehicle did not confirm: upload again before "
                          "starting it"),
])
def test_an_interrupted_upload_says_what_the_vehicle_holds(tmp_path, when, says):
    import os
    import signal
    import subprocess
    import sys

    from glidermission.export.mission_files import waypoints_text

    port = linkkit.free_port()
    path = tmp_path / "m.waypoints"
    path.write_text(waypoints_text(linkkit.synthetic_items(10)))
    vehicle = linkkit.HostileVehicle(port, "item 0 forever") if when == "during the upload" else None
    try:
        proc = subprocess.Popen([sys.executable, "-m", "glidermission", "upload", str(path), "--to",
                                 f"udpout:127.0.0.1:{port}", "--timeout", "60", "--deadline", "60"],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, process_group=0)
        time.sleep(5.0)  # started, and (with a vehicle) into the upload it never lets finish
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        if vehicle is not None:
            vehicle.close()
    assert proc.returncode == 130 and err.strip().splitlines() == [says], err
