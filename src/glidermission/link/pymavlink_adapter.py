"""The one place that reaches into pymavlink's internals, for the versions it was written against.

pymavlink chooses its dialect by an environment variable read at its first import, binds UDP listeners with
SO_REUSEADDR, stores a signed stream's timestamp before checking the signature, and keeps a stream parser that a
cut-off datagram would poison. Each is worked around here, and only here; `SUPPORTED` names the versions these
workarounds were checked on (tests/test_link.py pins the installed one against it).
"""

from __future__ import annotations

import os
import socket
import sys
import types
from collections.abc import Callable
from typing import Any

SUPPORTED = ((2, 4, 40), (2, 5, 0))  # from, and below
_DIALECT_CHOSEN = False


def version() -> tuple[int, ...]:
    """The installed pymavlink's version."""
    from importlib.metadata import version as installed

    return tuple(int(part) for part in installed("pymavlink").split(".")[:3] if part.isdigit())


def mavutil():
    """pymavlink's mavutil with the MAVLink 2 dialect (chosen once, before its first import)."""
    global _DIALECT_CHOSEN
    if not _DIALECT_CHOSEN:
        os.environ["MAVLINK20"] = "1"
        _DIALECT_CHOSEN = True
    from pymavlink import mavutil as mu

    return mu


def own_socket(conn: Any, sock: socket.socket) -> None:
    """Serve a udpin connection from a socket bound here (without SO_REUSEADDR: no second process on the port)."""
    conn.port.close()
    sock.setblocking(False)
    conn.port, conn.fd = sock, sock.fileno()


def check_signatures_with(conn: Any, check: Callable[..., bool]) -> None:
    """Replace the connection's signature check (pymavlink's moves a stream's clock before it verifies)."""
    conn.mav.check_signature = types.MethodType(check, conn.mav)


def reset_parser(mav: Any) -> None:
    """Forget a partial frame: a datagram carries whole frames, so what is left of one is garbage."""
    mav.buf = bytearray()
    mav.buf_index = 0
    mav.expected_length = sys.modules[type(mav).__module__].HEADER_LEN_V1 + 2
