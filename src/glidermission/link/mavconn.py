"""MAVLink 2 links with pymavlink (UDP, TCP, serial): addresses, signing keys, an exclusive UDP port, frames."""

from __future__ import annotations

import hashlib
import re
import socket
import time
from typing import Any

from ..errors import GlidermissionError, OptionError
from .peers import Peers
from .pymavlink_adapter import check_signatures_with, mavutil, own_socket, reset_parser
from .signing import check_signature

GCS_SYSTEM = 255
GCS_COMPONENT = 190  # MAV_COMP_ID_MISSIONPLANNER
VEHICLE_SYSTEM = 1
VEHICLE_COMPONENT = 1  # MAV_COMP_ID_AUTOPILOT1


class LinkError(GlidermissionError):
    """The vehicle refused, timed out or answered wrongly."""


def signing_key(hex_key: str | None = None, passphrase: str | None = None) -> bytes | None:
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


NETWORK = re.compile(r"(udpin|udpout|tcp|tcpin):([0-9A-Za-z.\-]+):(\d+)")
SERIAL = re.compile(r"(/dev/[^,]+|COM\d+)(?:,(\d+))?")
ROLES = {"vehicle": ("udpin", "tcpin", "serial"), "station": ("udpout", "udpin", "tcp", "tcpin", "serial")}
FORMS = {"udpin": "udpin:HOST:PORT (listen)", "udpout": "udpout:HOST:PORT (send to)", "tcp": "tcp:HOST:PORT",
         "tcpin": "tcpin:HOST:PORT (listen)", "serial": "a serial device such as /dev/ttyUSB0,57600"}


def link_kind(url: str, role: str) -> str:
    """The transport of a link address (udpin, udpout, tcp, tcpin or serial), refusing what `role` cannot use."""
    forms = ", ".join(FORMS[k] for k in ROLES[role])
    network, serial = NETWORK.fullmatch(url or ""), SERIAL.fullmatch(url or "")
    if network is not None:
        kind = network[1]
        if not 0 < int(network[3]) < 65536:
            raise OptionError(f"'{url}': the port must be 1..65535")
    elif serial is not None:
        kind = "serial"
        if serial[2] is not None and not 0 < int(serial[2]) <= 4_000_000:
            raise OptionError(f"'{url}': the baud rate must be a positive number such as 57600")
    else:
        raise OptionError(f"'{url}' is not a MAVLink link address; write one of: {forms}")
    if kind not in ROLES[role]:
        raise OptionError(f"'{url}': a {role} cannot use {kind}; write one of: {forms}")
    return kind


def connect(url: str, system: int, component: int, key: bytes | None) -> Any:
    """A MAVLink connection from a user's address (udp, tcp, serial), refused with one line when it is bad."""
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
    serial = SERIAL.fullmatch(url)
    device, extra = (serial[1], {"baud": int(serial[2] or 57600)}) if serial else (url, {"autoreconnect": False})
    try:
        conn = mu.mavlink_connection(device, source_system=system, source_component=component, dialect="common",
                                     **extra)
    except OSError as exc:
        raise LinkError(f"cannot open {url}: {exc.strerror or exc}; check the address (is the port in use, the "
                        "device there, the vehicle listening?)") from None
    if listening:
        own_socket(conn, own)
    if url.startswith("udpout:"):  # a connected socket: the system drops datagrams from any other address
        try:
            host, port = url[len("udpout:"):].rsplit(":", 1)
            conn.port.connect((socket.gethostbyname(host), int(port)))
        except OSError as exc:
            conn.close()
            raise LinkError(f"cannot send to {url}: {exc.strerror or exc}; check the address") from None
    if key is not None:
        # a callback that refuses everything: same acceptance as none, but pymavlink then counts each rejection
        conn.setup_signing(key, sign_outgoing=True, allow_unsigned_callback=lambda mav, msg_id: False)
        check_signatures_with(conn, check_signature)
    return conn


SILENT_S = 3.0  # a TCP station that has sent no good frame for this long gives its place to one waiting
REOPEN_S = 0.5  # between attempts to reopen a serial device that went away


def gone(conn: Any) -> None:
    """A serial device ready to read with nothing to read (or failing) is unplugged: reopen it, at most every
    REOPEN_S (its dead descriptor would otherwise spin the loop at full speed)."""
    time.sleep(REOPEN_S)
    reset = getattr(conn, "reset", None)
    if reset is not None:
        reset()


def stream_messages(conn: Any, timeout: float) -> list[Any]:
    """Every MAVLink frame now readable from a TCP or serial link (waiting up to `timeout` s for bytes).

    A listening TCP link serves one station at a time: it takes the next when the last hangs up (pymavlink's would
    wait on a dead one) or when the one it has has sent no good frame for SILENT_S while another waits (a peer
    that connects and says nothing, or only what fails the signature check, would hold it for ever).
    """
    import select

    listen = getattr(conn, "listen", None)
    now = time.monotonic()
    watch = [conn.fd]
    if listen is not None and conn.port is not None and now - getattr(conn, "heard_at", now) > SILENT_S:
        watch.append(listen)  # only then: a waiting station would otherwise wake every select
    ready, _, _ = select.select(watch, [], [], timeout)
    if not ready:
        return []
    if listen is not None and (conn.port is None or listen in ready):
        if conn.port is not None:  # the silent one makes way
            conn.port.close()
            conn.port, conn.fd = None, listen.fileno()
        conn.recv()  # accepts the station
        conn.heard_at = time.monotonic()
        return []
    try:
        data = conn.recv(4096)
    except OSError:  # a serial device unplugged
        data = b""
    if not data:
        if listen is not None and conn.port is not None:  # the station hung up
            conn.port.close()
            conn.port, conn.fd = None, listen.fileno()
        elif listen is None:
            gone(conn)
        return []
    messages = conn.mav.parse_buffer(bytes(data) if isinstance(data, (bytes, bytearray)) else data.encode()) or []
    for msg in messages:
        conn.post_message(msg)
    if any(msg.get_type() != "BAD_DATA" for msg in messages):
        conn.heard_at = time.monotonic()
    return messages


def datagram_messages(conn: Any, timeout: float, peers: Peers | None = None) -> list[Any]:
    """Every MAVLink frame of the next UDP datagram (waiting up to `timeout` s for one); with `peers`, only those
    of a peer, and only peers get replies.

    A datagram carries whole frames, so a frame cut off at its end is garbage and is dropped here; left in
    pymavlink's stream parser it would swallow the start of the next, good datagram.
    """
    import select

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
    reset_parser(mav)
    if peers is not None:
        now = time.monotonic()
        admitted = peers.heard(address, messages, now)
        conn.clients = peers.active(now)
        if not admitted:
            return []
    for msg in messages:
        conn.post_message(msg)
    return messages
