"""MAVLink 2 connections over UDP with pymavlink, signing keys, and per-peer replies."""

from __future__ import annotations

import hashlib
import hmac
import json
import os
import re
import socket
import time
import types
from pathlib import Path
from typing import Any

from ..errors import GlidermissionError, OptionError

GCS_SYSTEM = 255
GCS_COMPONENT = 190  # MAV_COMP_ID_MISSIONPLANNER
VEHICLE_SYSTEM = 1
VEHICLE_COMPONENT = 1  # MAV_COMP_ID_AUTOPILOT1


class LinkError(GlidermissionError):
    """The vehicle refused, timed out or answered wrongly."""


def mavutil():
    """pymavlink's mavutil with the MAVLink 2 dialect (it must be chosen before the first import)."""
    os.environ["MAVLINK20"] = "1"
    from pymavlink import mavutil as mu

    return mu


def signing_key(hex_key: str | None, passphrase: str | None) -> bytes | None:
    """32-byte secret from --signing-key HEX, or sha256(passphrase) as MAVProxy derives it."""
    if hex_key and passphrase:
        raise OptionError("give either --signing-key or --signing-passphrase, not both")
    if passphrase:
        return hashlib.sha256(passphrase.encode()).digest()
    if hex_key:
        if not re.fullmatch(r"[0-9a-fA-F]{64}", hex_key.strip()):
            raise OptionError("--signing-key must be 64 hexadecimal digits (32 bytes)")
        return bytes.fromhex(hex_key.strip())
    return None


def check_url(url: str, expected: str) -> None:
    if not re.fullmatch(rf"{expected}:[0-9A-Za-z.\-]+:\d+", url or ""):
        raise OptionError(f"'{url}' is not a MAVLink UDP address; write it as {expected}:127.0.0.1:14550")


def connect(url: str, system: int, component: int, key: bytes | None) -> Any:
    mu = mavutil()
    listening = url.startswith("udpin:")
    if listening:  # bound here without SO_REUSEADDR (pymavlink sets it), so no second process can share the port
        host, port = url[len("udpin:"):].rsplit(":", 1)
        own = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            own.bind((host, int(port)))
        except OSError as exc:
            own.close()
            raise LinkError(f"cannot listen on {url}: {exc.strerror or exc}; is another vehicle already running "
                            "there? Stop it or pick another --listen port") from None
        url = f"udpin:{host}:0"
    try:
        conn = mu.mavlink_connection(url, source_system=system, source_component=component, dialect="common",
                                     autoreconnect=False)
    except OSError as exc:
        raise LinkError(f"cannot open {url}: {exc.strerror or exc}; is the port already in use?") from None
    if listening:
        conn.port.close()
        own.setblocking(False)
        conn.port, conn.fd = own, own.fileno()
    if key is not None:
        # a callback that refuses everything: same acceptance as none, but pymavlink then counts each rejection
        conn.setup_signing(key, sign_outgoing=True, allow_unsigned_callback=lambda mav, msg_id: False)
        conn.mav.check_signature = types.MethodType(check_signature, conn.mav)
    return conn


def check_signature(mav: Any, msgbuf: bytearray, system: int, component: int) -> bool:
    """pymavlink's check, in the safe order: a stream's timestamp moves only for a frame whose signature verifies.

    pymavlink stores the timestamp first, so one forged frame with a far-future timestamp and the station's ids
    would make every genuine frame after it look old.
    """
    signing = mav.signing
    digest = hashlib.sha256(signing.secret_key + bytes(msgbuf[:-6])).digest()[:6]
    if not hmac.compare_digest(digest, bytes(msgbuf[-6:])):
        return False
    low, high = mav.mav_sign_unpacker.unpack(msgbuf[-12:-6])
    timestamp = low + (high << 32)
    stream = (msgbuf[-13], system, component)
    last = signing.stream_timestamps.get(stream)
    if last is not None and timestamp <= last:
        return False  # a replay
    floor = getattr(mav, "signing_floor", None)
    if last is None and floor is not None and timestamp < floor:
        return False  # older than our start, and we kept no record of its stream: perhaps a replay
    if last is None and timestamp + 6_000_000 < signing.timestamp:
        return False  # a new stream more than a minute behind our clock
    signing.stream_timestamps[stream] = timestamp
    signing.timestamp = max(signing.timestamp, timestamp)
    return True


SIGNING_EPOCH = 1420070400  # 2015-01-01 UTC: signing timestamps count 10 µs from it


def follow_clock(mav: Any) -> None:
    """Keep our signing timestamp at least the wall clock, as MAVLink asks: pymavlink only adds one per frame, so
    a long-running end would fall behind and look like a replay to a peer that restarted since."""
    signing = getattr(mav, "signing", None)
    if signing is not None and signing.secret_key is not None:
        signing.timestamp = max(signing.timestamp, int((time.time() - SIGNING_EPOCH) * 1e5))


class SigningState:
    """The signing timestamps kept across restarts in a small JSON file, so that a frame captured before a restart
    is not taken again; without a file the wall clock at start is the floor of every new stream."""

    def __init__(self, mav: Any, path: Path | None):
        self.mav, self.path, self.saved_at, self.written = mav, path, 0.0, ""
        signing = mav.signing
        if path is None or not path.is_file():
            mav.signing_floor = signing.timestamp
            return
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
            signing.timestamp = max(signing.timestamp, int(doc["timestamp"]))
            for link, system, component, stamp in doc["streams"]:
                signing.stream_timestamps[(int(link), int(system), int(component))] = int(stamp)
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise LinkError(f"{path}: not a readable signing state ({exc}); delete it to start afresh (frames "
                            "captured in the last minute could then be replayed)") from None

    def save(self, now: float, every: float = 1.0) -> None:
        if self.path is None or now - self.saved_at < every:
            return
        signing = self.mav.signing
        doc = {"timestamp": signing.timestamp,
               "streams": [[*k, v] for k, v in sorted(signing.stream_timestamps.items())]}
        self.saved_at = now
        text = json.dumps(doc)
        if text == self.written:
            return
        tmp = self.path.with_name(self.path.name + ".tmp")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, self.path)
        self.written = text


class Peers:
    """The addresses a listening vehicle answers: those that sent a valid frame (an authenticated one, when signing
    is on; garbage never counts), until they are idle for IDLE_S; at most MAX, and a newcomer evicts the longest
    idle peer that never sent a heartbeat before any that did (a flood of one-frame senders cannot push a station out).

    pymavlink's udpin answers every address that ever sent a byte, forever: strangers would receive the
    vehicle's replies and a flood of one-byte senders would slow every reply.
    """

    IDLE_S = 30.0
    MAX = 16

    def __init__(self) -> None:
        self.seen: dict[tuple[str, int], tuple[float, bool]] = {}  # last heard, has sent a heartbeat

    def heard(self, address: tuple[str, int], messages: list[Any], now: float) -> bool:
        """Whether this datagram's messages come from a peer (admitting a new one)."""
        good = [m for m in messages if m.get_type() != "BAD_DATA" and not m.get_type().startswith("UNKNOWN_")]
        # (pymavlink passes frames of unknown ids on unchecked: neither CRC nor signature verified)
        if not good:
            return address in self.seen
        if address not in self.seen and len(self.seen) >= self.MAX:
            del self.seen[min(self.seen, key=lambda a: (self.seen[a][1], self.seen[a][0]))]
        beat = any(m.get_type() == "HEARTBEAT" for m in good) or self.seen.get(address, (0.0, False))[1]
        self.seen[address] = (now, beat)
        return True

    def active(self, now: float) -> set[tuple[str, int]]:
        for address in [a for a, (t, _) in self.seen.items() if now - t > self.IDLE_S]:
            del self.seen[address]
        return set(self.seen)


def datagram_messages(conn: Any, timeout: float, peers: Peers | None = None) -> list[Any]:
    """Every MAVLink frame of the next UDP datagram (waiting up to `timeout` s for one); with `peers`, only those
    of a peer, and only peers get replies.

    A datagram carries whole frames, so a frame cut off at its end is garbage and is dropped here; left in
    pymavlink's stream parser it would swallow the start of the next, good datagram.
    """
    import select
    import sys

    ready, _, _ = select.select([conn.port], [], [], timeout)
    if not ready:
        return []
    try:
        data, address = conn.port.recvfrom(65535)
    except OSError:  # EAGAIN, or an ICMP error of an earlier send
        return []
    if not data:
        return []
    mav = conn.mav
    messages = []
    msg = mav.parse_char(data)
    while msg is not None:
        messages.append(msg)
        msg = mav.parse_char(b"")
    mav.buf = bytearray()
    mav.buf_index = 0
    mav.expected_length = sys.modules[type(mav).__module__].HEADER_LEN_V1 + 2
    if peers is not None:
        now = time.monotonic()
        admitted = peers.heard(address, messages, now)
        conn.clients = peers.active(now)
        if not admitted:
            return []
    for msg in messages:
        conn.post_message(msg)
    return messages
