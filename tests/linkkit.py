"""Test-side MAVLink helpers: free ports, a vehicle in a thread, a lossy relay, an independent vehicle."""

from __future__ import annotations

import os
import random
import socket
import subprocess
import sys
import threading
import time
from contextlib import contextmanager

os.environ["MAVLINK20"] = "1"

from pymavlink import mavutil  # noqa: E402

from glidermission.export.mavlink_items import MissionItem  # noqa: E402

_PORTS = iter(range(1000))


def free_port() -> int:
    """A port free for UDP and TCP on 127.0.0.1, for a peer to bind later: each pytest-xdist worker walks its own
    thousand below the system's ephemeral range, so that neither another worker nor the system hands it out
    before the test binds it."""
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0")[2:]
    base = 20_000 + 1000 * (int(worker) % 12 if worker.isdigit() else 0)
    for k in _PORTS:
        port = base + k
        try:
            for kind in (socket.SOCK_DGRAM, socket.SOCK_STREAM):
                with socket.socket(socket.AF_INET, kind) as s:
                    s.bind(("127.0.0.1", port))
        except OSError:
            continue
        return port
    raise RuntimeError("no free port left in this worker's range")


@contextmanager
def vehicle_thread(world, port: int | None, key: bytes | None = None, seconds: float = 120.0, glide=None,
                   url: str | None = None, **kw):
    from glidermission.travel import GlideSettings
    from glidermission.vehicle.glider import SimulatedGlider

    glider = SimulatedGlider(url or f"udpin:127.0.0.1:{port}", world, glide or GlideSettings(), key=key, **kw)
    stop = time.monotonic() + seconds
    thread = threading.Thread(target=glider.serve, kwargs={"until": stop}, daemon=True)
    thread.start()
    try:
        yield glider
    finally:
        glider.stop()
        thread.join(timeout=5)


def raw_link(port: int, system: int, key: bytes | None = None):
    """A peer written with raw pymavlink that has exchanged heartbeats with the vehicle."""
    conn = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=system, source_component=190)
    if key is not None:
        conn.setup_signing(key, sign_outgoing=True)
    conn.mav.heartbeat_send(6, 8, 0, 0, 0)
    assert conn.recv_match(type="HEARTBEAT", blocking=True, timeout=5) is not None
    return conn


def upload_raw(conn, items: list[MissionItem], timeout: float = 5.0):
    """The mission protocol from the station's side, in a few lines: returns the final MISSION_ACK."""
    from glidermission.link.items import send_item

    conn.mav.mission_count_send(1, 1, len(items), 0)
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        msg = conn.recv_match(type=["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"], blocking=True,
                              timeout=0.5)
        if msg is None:
            continue
        if msg.get_type() == "MISSION_ACK":
            return msg
        send_item(conn.mav, (1, 1), items[msg.seq])
    return None


def synthetic_items(n: int, lat0: float = 22.0, lon0: float = 123.0) -> list[MissionItem]:
    """Home, a speed change, then alternating deepest points and surfacings: n items in all."""
    items = [MissionItem(0, 16, 3, (0.0, 0.0, 0.0, float("nan")), lat0, lon0, 0.0, current=1),
             MissionItem(1, 178, 3, (0.0, 0.3, -1.0, 0.0), 0.0, 0.0, 0.0)]
    k = 0
    while len(items) < n:
        deep = len(items) % 2 == 0
        k += 1
        items.append(MissionItem(len(items), 16, 3, (0.0, 0.0, 0.0, 45.0 if deep else float("nan")),
                                 lat0 + 0.01 * k, lon0 + 0.01 * k, -200.0 if deep else 0.0))
    return items[:n]


class LossyRelay:
    """A UDP relay between a client and a vehicle that drops, duplicates and reorders packets each way."""

    def __init__(self, vehicle_port: int, drop: float = 0.2, duplicate: float = 0.05, reorder: float = 0.1,
                 seed: int = 1):
        self.listen = free_port()
        self.vehicle = ("127.0.0.1", vehicle_port)
        self.drop, self.duplicate, self.reorder = drop, duplicate, reorder
        self.rng = random.Random(seed)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", self.listen))
        self.up = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)  # to the vehicle, from one port
        self.up.bind(("127.0.0.1", 0))
        self.client = None
        self.held: list[tuple[socket.socket, bytes, tuple]] = []
        self.running = True
        self.stats = {"dropped": 0, "duplicated": 0, "reordered": 0, "passed": 0}
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _send(self, sock, data, address):
        if self.rng.random() < self.drop:
            self.stats["dropped"] += 1
            return
        copies = 2 if self.rng.random() < self.duplicate else 1
        self.stats["duplicated"] += copies - 1
        for _ in range(copies):
            if self.rng.random() < self.reorder:
                self.held.append((sock, data, address))  # goes out after the next packet
                self.stats["reordered"] += 1
            else:
                sock.sendto(data, address)
                self.stats["passed"] += 1
                while self.held:
                    s, d, a = self.held.pop(0)
                    s.sendto(d, a)

    def _run(self):
        import select

        while self.running:
            ready, _, _ = select.select([self.sock, self.up], [], [], 0.05)
            for s in ready:
                data, address = s.recvfrom(65535)
                if s is self.sock:
                    self.client = address
                    self._send(self.up, data, self.vehicle)
                elif self.client is not None:
                    self._send(self.sock, data, self.client)

    def close(self):
        self.running = False
        self.thread.join(timeout=2)
        self.sock.close()
        self.up.close()


class RawVehicle:
    """A vehicle written with raw pymavlink on its own thread: a heartbeat twice a second to its peers, and each
    message it hears handed to `answer`."""

    poll = 0.05

    def __init__(self, port: int):
        self.conn = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=1, source_component=1)
        self.count = 0
        self.running = True
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        last_hb = 0.0
        while self.running:
            if time.monotonic() - last_hb > 0.5 and self.conn.clients:
                self.conn.mav.heartbeat_send(12, 3, 0, 0, 3)
                last_hb = time.monotonic()
            msg = self.conn.recv_match(blocking=True, timeout=self.poll)
            if msg is not None:
                self.answer(self.conn.mav, msg, (msg.get_srcSystem(), msg.get_srcComponent()))

    def answer(self, mav, msg, peer):
        raise NotImplementedError

    def close(self):
        self.running = False
        self.thread.join(timeout=2)
        self.conn.close()


class MinimalVehicle(RawVehicle):
    """An independent mission store written with raw pymavlink, to test our client against."""

    def __init__(self, port: int):
        self.items: dict[int, object] = {}
        super().__init__(port)

    def answer(self, mav, msg, peer):
        t = msg.get_type()
        if t == "MISSION_COUNT":
            self.count = msg.count
            self.items = {}
            mav.mission_request_int_send(*peer, 0, 0)
        elif t == "MISSION_ITEM_INT":
            self.items[msg.seq] = msg
            if len(self.items) == self.count:
                mav.mission_ack_send(*peer, 0, 0)
            else:
                mav.mission_request_int_send(*peer, msg.seq + 1, 0)
        elif t == "MISSION_REQUEST_LIST":
            mav.mission_count_send(*peer, self.count, 0)
        elif t == "MISSION_REQUEST_INT":
            m = self.items[msg.seq]
            mav.mission_item_int_send(*peer, m.seq, m.frame, m.command, m.current, m.autocontinue, m.param1,
                                      m.param2, m.param3, m.param4, m.x, m.y, m.z, 0)


class HostileVehicle(RawVehicle):
    """A vehicle written with raw pymavlink that speaks the protocol but never lets an upload finish honestly."""

    poll = 0.02

    def __init__(self, port: int, mode: str):
        self.mode = mode
        self.k = 0
        super().__init__(port)

    def answer(self, mav, msg, peer):
        t = msg.get_type()
        if t == "MISSION_COUNT":
            self.count = msg.count
            if self.mode == "early acks":
                for _ in range(20):
                    mav.mission_ack_send(*peer, 0, 0)
            else:
                mav.mission_request_int_send(*peer, 0, 0)
        elif t == "MISSION_ITEM_INT":
            if self.mode == "item 0 forever":
                mav.mission_request_int_send(*peer, 0, 0)
            elif self.mode == "cycles":
                self.k = (self.k + 1) % self.count
                mav.mission_request_int_send(*peer, self.k, 0)
            elif msg.seq == self.count - 1:
                mav.mission_ack_send(*peer, 0, 0)
            else:
                mav.mission_request_int_send(*peer, msg.seq + 1, 0)
        elif t == "MISSION_REQUEST_LIST":
            mav.mission_count_send(*peer, 65_535, 0)  # claims more than it was given
        elif t == "MISSION_REQUEST_INT":
            mav.mission_item_int_send(*peer, msg.seq, 6, 16, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0)


def start_vehicle_process(port: int, *extra: str) -> subprocess.Popen:
    """`glidermission vehicle` in its own process, listening on `port`, once it says it is up."""
    proc = subprocess.Popen([sys.executable, "-m", "glidermission", "vehicle", "--listen",
                             f"udpin:127.0.0.1:{port}", *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    assert "simulated glider" in proc.stdout.readline()
    return proc


def stop(proc: subprocess.Popen) -> str:
    proc.terminate()
    out, err = proc.communicate(timeout=20)
    return out + err
