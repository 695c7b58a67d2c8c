"""Following a flying vehicle from the ground station: its surfacings, its words and its positions, until the
mission is over."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Protocol

from .client import GroundStation
from .mavconn import LinkError
from .protocol import StatusText


class TelemetrySink(Protocol):
    """Where a followed mission's telemetry goes (record.telemetry_log writes it to MCAP)."""

    def position(self, ns: int, lat: float, lon: float, altitude_m: float) -> None: ...

    def status(self, ns: int, text: str, warning: bool) -> None: ...


def monitor(gs: GroundStation, surfacings: int, sink: TelemetrySink, on_progress: Callable[[int, int, str], None],
            idle_timeout: float = 60.0,
            on_surfacing: Callable[[tuple[float, float], float], int | None] | None = None) -> str:
    """Follow a flying vehicle until it reports the mission complete (or stopped), its telemetry into `sink`;
    return the vehicle's last word."""
    return _follow(gs, surfacings, sink, on_progress, idle_timeout, on_surfacing)


def _follow(gs: GroundStation, surfacings: int, record: TelemetrySink, on_progress: Callable[[int, int, str], None],
            idle_timeout: float, on_surfacing: Callable[[tuple[float, float], float], int | None] | None) -> str:
    """Until the vehicle's last word; `on_surfacing((lat, lon), mission seconds)` hears of every surfacing fix,
    while the vehicle waits at the surface, and returns the surfacings of a new mission it uploaded (None: the
    mission stands); the count goes on from there."""
    done, base = 0, 0
    texts = StatusText()
    reached: set[int] = set()
    fix: tuple[float, float] | None = None
    clock = 0.0
    last_heard = time.monotonic()
    while True:
        msg = gs.recv(["MISSION_ITEM_REACHED", "STATUSTEXT", "GLOBAL_POSITION_INT", "MISSION_CURRENT"], 1.0)
        if msg is None:
            if time.monotonic() - last_heard > idle_timeout:
                raise LinkError(f"the vehicle went silent for {idle_timeout:g} s during the mission")
            continue
        last_heard = time.monotonic()
        ns = time.time_ns()
        kind = msg.get_type()
        if kind == "GLOBAL_POSITION_INT":
            record.position(ns, msg.lat / 1e7, msg.lon / 1e7, msg.relative_alt / 1000.0)
            if msg.relative_alt >= 0:  # at the surface: a fix
                fix, clock = (msg.lat / 1e7, msg.lon / 1e7), msg.time_boot_ms / 1000.0
        elif kind == "STATUSTEXT":
            text = texts.feed(msg)
            if text is None:
                continue
            record.status(ns, text, warning=msg.severity < 6)
            on_progress(done, surfacings, f"vehicle: {text}")
            if text.startswith("mission complete") or msg.severity <= 3:
                return text
            if text.startswith("surfacing ") and on_surfacing is not None and fix is not None:
                fresh = on_surfacing(fix, clock)
                if fresh is not None:  # a new mission from here: its items, its surfacings
                    base, reached, surfacings = done, set(), done + fresh
                last_heard = time.monotonic()
        elif kind == "MISSION_ITEM_REACHED":
            reached.add(msg.seq)  # a vehicle pushed back reaches an item again: counted once
            done = min(base + len(reached), surfacings)
            on_progress(done, surfacings, f"surfaced: reached item {msg.seq}")
