"""Links pilots use besides UDP: TCP (MAVProxy, SITL) and serial radios (a pty pair), and what a silent link says."""

from __future__ import annotations

import hashlib
import os
import select
import threading
import time
import tty

import linkkit
import pytest
from conftest import invoke, reported, run_cli

from glidermission.export.mission_files import read_waypoints, waypoints_text
from glidermission.ocean.build import load_environment
from glidermission.resources import demo_mission
from glidermission.usecases.spec import load_mission


@pytest.fixture(scope="module")
def world():
    spec = load_mission(demo_mission())
    return load_environment(spec.environment, spec.vehicle.speed_mps, spec.vehicle.min_water_m)


@pytest.fixture
def mission_file(tmp_path):
    path = tmp_path / "m.waypoints"
    path.write_text(waypoints_text(linkkit.synthetic_items(40)))
    return path


def test_upload_over_tcp_and_again_after_the_first_station_hung_up(world, mission_file):
    port = linkkit.free_port()
    with linkkit.vehicle_thread(world, None, url=f"tcpin:127.0.0.1:{port}", seconds=60) as glider:
        for _ in range(2):  # the vehicle takes the next station once the first has closed its connection
            result = run_cli("upload", mission_file, "--to", f"tcp:127.0.0.1:{port}", timeout=60)
            assert result.returncode == 0, result.stderr
            assert "holds exactly the mission: 40 MAVLink mission items (19 surfacings)" in result.stdout
        held, sent = glider.mission, read_waypoints(mission_file)
        assert [i.command for i in held] == [i.command for i in sent]
        assert all(abs(a.lat - b.lat) < 1e-7 and abs(a.lon - b.lon) < 1e-7 and a.alt == b.alt  # int32 1e-7 deg
                   for a, b in zip(held, sent, strict=True))


class PtyPair:
    """Two pseudo-terminals joined back to back, as a pair of radios (socat pty,raw pty,raw)."""

    def __init__(self):
        self.ends = [os.openpty() for _ in range(2)]
        for _, follower in self.ends:
            tty.setraw(follower)
        self.names = [os.ttyname(follower) for _, follower in self.ends]
        self.running = True
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        a, b = self.ends[0][0], self.ends[1][0]
        while self.running:
            ready, _, _ = select.select([a, b], [], [], 0.1)
            for fd in ready:
                try:
                    data = os.read(fd, 65536)
                except OSError:
                    continue
                os.write(b if fd == a else a, data)

    def close(self):
        self.running = False
        self.thread.join(timeout=5)
        for pair in self.ends:
            for fd in pair:
                os.close(fd)


def test_upload_over_a_serial_radio_link_signed(world, mission_file):
    pair = PtyPair()
    key = hashlib.sha256(b"radio-link").digest()
    try:
        with linkkit.vehicle_thread(world, None, key=key, url=f"{pair.names[0]},57600", seconds=60) as glider:
            result = run_cli("upload", mission_file, "--to", f"{pair.names[1]},57600", "--signing-passphrase",
                             "radio-link", timeout=60)
            assert result.returncode == 0, result.stderr
            assert len(glider.mission) == 40
            wrong = run_cli("upload", mission_file, "--to", f"{pair.names[1]},57600", "--signing-passphrase",
                            "not-it", "--timeout", "3", timeout=60)
    finally:
        pair.close()
    assert wrong.returncode == 2 and "Traceback" not in wrong.stderr
    assert "none was signed with this key" in wrong.stderr and "passphrase" in wrong.stderr


def test_a_silent_link_says_why(world, mission_file):
    closed = linkkit.free_port()
    result = run_cli("upload", mission_file, "--to", f"udpout:127.0.0.1:{closed}", "--timeout", "2")
    assert result.returncode == 2 and "nothing listens there (the port is closed)" in result.stderr
    port = linkkit.free_port()
    key = hashlib.sha256(b"the vehicle's").digest()
    with linkkit.vehicle_thread(world, port, key=key, seconds=30):
        time.sleep(0.3)
        wrong = run_cli("upload", mission_file, "--to", f"udpout:127.0.0.1:{port}", "--timeout", "2",
                        "--signing-passphrase", "a-guess")
        unsigned = run_cli("upload", mission_file, "--to", f"udpout:127.0.0.1:{port}", "--timeout", "2")
    assert wrong.returncode == 2 and "--signing-passphrase" in wrong.stderr and "is the vehicle's" in wrong.stderr
    assert unsigned.returncode == 2 and "give --signing-key or --signing-passphrase" in unsigned.stderr
    assert "nothing listens" not in wrong.stderr + unsigned.stderr


@pytest.mark.parametrize(("args", "said"), [
    (("upload", "M", "--to", "127.0.0.1:14550"), "is not a MAVLink link address; write one of: udpout:HOST:PORT"),
    (("upload", "M", "--to", "udpout:127.0.0.1:70000"), "the port must be 1..65535"),
    (("vehicle", "--listen", "udpout:127.0.0.1:14550"), "a vehicle cannot use udpout"),
    (("vehicle", "--listen", "tcp:127.0.0.1:5760"), "a vehicle cannot use tcp"),
])
def test_link_addresses_are_checked_with_the_forms_that_work(mission_file, args, said):
    ran = invoke(*[str(mission_file) if a == "M" else a for a in args])
    assert ran.returncode == 2 and ran.escaped is None
    assert said in ran.stderr and len(reported(ran.stderr)) == 1


def test_a_station_can_wait_for_the_vehicle_on_udpin(mission_file):
    port = linkkit.free_port()
    ran = run_cli("upload", mission_file, "--to", f"udpin:127.0.0.1:{port}", "--timeout", "1")
    assert ran.returncode == 2 and f"no heartbeat from a vehicle at udpin:127.0.0.1:{port} within 1 s" in ran.stderr


@pytest.mark.parametrize("squatter", ["says nothing", "sends frames signed with another key"])
def test_a_tcp_peer_that_holds_the_link_without_a_good_frame_makes_way(world, mission_file, squatter):
    """A vehicle serves one TCP station at a time: a connection with no good frame for SILENT_S gives way to the
    station waiting behind it, signing on."""
    import socket

    from glidermission.link.mavconn import SILENT_S

    port = linkkit.free_port()
    key = hashlib.sha256(b"tcp-link").digest()
    with linkkit.vehicle_thread(world, None, key=key, url=f"tcpin:127.0.0.1:{port}", seconds=60) as glider:
        hold = socket.create_connection(("127.0.0.1", port))
        stop = threading.Event()

        def forge():
            mav = linkkit.mavutil.mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
            mav.signing.secret_key, mav.signing.sign_outgoing = hashlib.sha256(b"guess").digest(), True
            while not stop.wait(0.3):
                try:
                    hold.sendall(mav.heartbeat_encode(6, 8, 0, 0, 0).pack(mav))
                except OSError:  # the vehicle closed it: made way
                    return

        forger = threading.Thread(target=forge, daemon=True)
        if squatter != "says nothing":
            forger.start()
        try:
            time.sleep(0.5)  # the squatter holds the link first
            began = time.monotonic()
            result = run_cli("upload", mission_file, "--to", f"tcp:127.0.0.1:{port}", "--signing-passphrase",
                             "tcp-link", timeout=60)
            took = time.monotonic() - began
        finally:
            stop.set()
            if forger.is_alive():
                forger.join(timeout=5)
            hold.close()
        assert result.returncode == 0, result.stderr
        assert len(glider.mission) == 40
    assert took > SILENT_S - 1.0  # it did wait behind the squatter, then got the link
    print(f"TCP squatter that {squatter}: the station got the link after {took:.1f} s")


def test_an_unplugged_serial_radio_does_not_spin_the_vehicle(world, monkeypatch):
    """The radio's device goes away under a flying vehicle: it tries to reopen it now and then, it does not read
    the dead descriptor in a loop at full speed."""
    from glidermission.link import mavconn

    calls = []
    real = mavconn.stream_messages
    monkeypatch.setattr(mavconn, "stream_messages", lambda conn, timeout: calls.append(1) or real(conn, timeout))
    pair = PtyPair()
    with linkkit.vehicle_thread(world, None, url=f"{pair.names[0]},57600", seconds=30) as glider:
        time.sleep(0.5)
        pair.close()  # unplugged
        time.sleep(0.5)
        before = len(calls)
        time.sleep(2.0)
        reads = len(calls) - before
        assert glider.running
    assert reads < 50, reads  # 2 s at REOPEN_S between attempts is a handful; a spinning loop is tens of thousands
