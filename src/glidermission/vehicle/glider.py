"""A simulated glider on MAVLink 2: the mission protocol, and the surfacing loop when it flies.

It flies with its own glide settings (speed, glide ratio, clearance, minimum and maximum dive depth;
DO_CHANGE_SPEED in the mission wins for the speed) through its world, a GridMap.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from shapely.geometry import Point, Polygon

from ..ahead_of_time import prepare
from ..errors import PlanningError
from ..export.fence_items import fence_polygons
from ..export.mavlink_items import MissionItem
from ..link import mavconn
from ..link.items import fence_item_result
from ..link.mavconn import VEHICLE_COMPONENT, VEHICLE_SYSTEM, connect, mavutil
from ..link.peers import Peers
from ..link.signing import SigningState, follow_clock
from ..ocean.flow import FlowField
from ..ocean.gridmap import GridMap
from ..travel.mission import GlideSettings
from . import modes
from .commands import Commands
from .flight import Flight, Surfaced
from .mission_server import MissionServer
from .telemetry import Telemetry

TELEMETRY_PERIOD = 0.5  # wall-clock seconds between position reports in flight


class SimulatedGlider(Commands):
    """The vehicle this project ships: a glider on MAVLink that takes missions and flies them in a grid's sea."""
    def __init__(self, url: str, world: GridMap, glide: GlideSettings, speedup: float = 1.0,
                 key: bytes | None = None, log_path: Path | None = None, dt: float = 10.0, mode: str = "closed-loop",
                 surface_wait: float = 0.0, echo: Callable[[str], None] | None = None,
                 position: tuple[float, float] | None = None):
        prepare()  # the kernels its flights need, before it listens: a first-use build would stall its link
        self.ml = mavutil().mavlink
        self.conn = connect(url, VEHICLE_SYSTEM, VEHICLE_COMPONENT, key)
        self.datagrams = mavconn.link_kind(url, "vehicle") == "udpin"  # else TCP or serial: one station at a time
        self.peers = Peers()
        self.signing_state = None if key is None else SigningState(
            self.conn.mav, None if log_path is None else log_path.with_name(log_path.name + ".signing.json"))
        self.world = world
        self.flow = FlowField.from_grid(world)
        self.glide = glide
        self.speedup = speedup
        self.dt = dt
        self.mode = mode
        self.server = MissionServer(self.conn.mav, self._mission_changed)
        self.fence = MissionServer(self.conn.mav, self._fence_changed, kind=1, result=fence_item_result)
        self.polygons: list = []  # the fence's exclusion polygons (shapely, lon/lat)
        self.telemetry = Telemetry(self.conn.mav, log_path, echo)
        self.flight: Flight | None = None
        self.surface_wait = surface_wait  # wall seconds at the surface after each surfacing, for the station
        self.holding_until: float | None = None  # at the surface until then (and while an upload goes on)
        self.next_heartbeat = 0.0
        self.next_telemetry = 0.0
        self.last_wall = time.monotonic()
        self.errors = 0
        self.running = True
        self.acceptance_m = 0.5 * world.cell_size_m  # a surfacing this near its waypoint has reached it
        self.position = position  # where it is deployed (default: the middle of its sea)

    @property
    def mission(self) -> list[MissionItem]:
        return self.server.mission

    def _clock(self) -> float:
        return self.flight.t if self.flight is not None else 0.0

    def _mission_changed(self, items: list[MissionItem]) -> None:
        f = self.flight
        if f is not None and not f.done and items and self.holding_until is not None:
            try:  # at the surface: fly the new mission on from here
                self.flight = Flight(items, self.glide, self.flow, self.world.crs, self.mode, self.dt, resume=f)
                self.telemetry.status(f"new mission of {len(items)} items: flying it from here", self._clock(),
                                      announce=True)
                return
            except PlanningError as exc:
                f.done = True
                self.telemetry.status(f"new mission refused in flight: {exc}"[:50], self._clock(), severity=3,
                                      announce=True)
                return
        if f is not None and not f.done:
            f.done = True
            self.telemetry.status("mission replaced in flight: stopped" if items else
                                  "mission cleared in flight: stopped", self._clock(), severity=4, announce=True)
        if items:
            self.telemetry.status(f"mission of {len(items)} items accepted", self._clock(), announce=True)

    def handle(self, msg: Any) -> None:
        kind = msg.get_type()
        if kind == "BAD_DATA":
            return
        peer = (msg.get_srcSystem(), msg.get_srcComponent())
        if peer[0] == VEHICLE_SYSTEM and peer[1] == VEHICLE_COMPONENT:
            return  # our own echo
        if getattr(msg, "target_system", 0) not in (0, VEHICLE_SYSTEM):
            return  # for another system
        if getattr(msg, "target_component", 0) not in (0, VEHICLE_COMPONENT):
            return  # for another component of ours (a camera, a gimbal): not the autopilot's to answer
        if getattr(msg, "mission_type", 0) not in (0, 1) and kind.startswith("MISSION"):  # rally points
            return
        s = self.fence if getattr(msg, "mission_type", 0) == 1 else self.server
        if kind == "MISSION_COUNT":
            s.on_count(msg, peer)
        elif kind in ("MISSION_ITEM_INT", "MISSION_ITEM"):
            s.on_item(msg, peer)
        elif kind == "MISSION_REQUEST_LIST":
            s.on_request_list(peer)
        elif kind in ("MISSION_REQUEST_INT", "MISSION_REQUEST"):
            s.on_request(msg, peer, kind == "MISSION_REQUEST_INT")
        elif kind == "MISSION_CLEAR_ALL":
            s.on_clear(peer)
        elif kind == "MISSION_SET_CURRENT":
            seq = int(msg.seq)
            if self.flight is not None and not self.flight.done and self.flight.set_current(seq):
                n = len(self.mission)
                self.conn.mav.mission_current_send(seq, n, 2, 0)
        elif kind == "COMMAND_LONG":
            self._on_command(msg, peer)
        elif kind == "SET_MODE" and int(msg.base_mode) & self.ml.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            self._on_mode(self.ml.MAV_CMD_DO_SET_MODE, *modes.decoded(int(msg.custom_mode)), peer)

    # ---- flying --------------------------------------------------------------------------------------------
    def _fence_changed(self, items: list[MissionItem]) -> None:
        """A new fence, whole: its exclusion polygons are what the vehicle reports itself inside."""
        try:
            self.polygons = [Polygon(p) for p in fence_polygons(items)]
        except PlanningError as exc:
            self.polygons = []
            self.telemetry.status(f"fence not held: {exc}", self._clock(), severity=4, announce=True)
            return
        self.telemetry.status(f"fence of {len(self.polygons)} exclusion polygons accepted", self._clock(),
                              announce=True)

    def _next_cycle(self) -> None:
        f = self.flight
        command = f.next_cycle()
        if command is None:
            n = len(self.mission)
            if n:
                self.conn.mav.mission_current_send(n - 1, n, 5, 0)
            reason = f.stopped_because
            self.telemetry.status(f"mission stopped: {reason}" if reason else "mission complete", f.t,
                                  severity=3 if reason else 6, announce=True)
            return
        self.telemetry.command(f.t, f.cycles, command, f.fix)

    def _advance(self, wall_dt: float) -> None:
        f = self.flight
        if f is None or f.done:
            return
        event = f.advance(wall_dt * self.speedup)
        if event is None:
            return
        if not isinstance(event, Surfaced):
            self.telemetry.status(event, f.t, severity=2, announce=True)
            return
        if event.underwater:  # a yo's top: on by dead reckoning; no fix, no surfacing to report, no surface wait
            self.conn.mav.mission_current_send(min(event.item + 1, len(self.mission) - 1), len(self.mission), 2, 0)
            self.telemetry.status(f"yo top {event.waypoint}/{event.of} underwater (dead reckoning)", f.t)
            self._next_cycle()
            return
        self.telemetry.position(f.t, f.fix, depth=0.0)
        n = len(self.mission)
        reached = event.error_m <= self.acceptance_m  # only a waypoint really reached is reported reached
        if reached:
            self.conn.mav.mission_item_reached_send(event.item)
        self.conn.mav.mission_current_send(min(event.item + 1, n - 1) if reached else event.item, n, 2, 0)
        self.telemetry.status(f"surfacing {event.waypoint}/{event.of}, {event.error_m:.0f} m off the waypoint"
                              + ("" if reached else " (not reached)"), f.t)
        self.telemetry.surfaced(f.t, f.fix)
        inside = [k for k, p in enumerate(self.polygons) if p.intersects(Point(f.fix[1], f.fix[0]))]
        if inside:
            self.telemetry.status(f"surfaced inside no-go fence polygon {inside[0] + 1} at {f.fix[0]:.5f},"
                                  f"{f.fix[1]:.5f}", f.t, severity=4, announce=True)
        if self.surface_wait > 0:
            self.holding_until = time.monotonic() + self.surface_wait
        else:
            self._next_cycle()

    # ---- the loop ---------------------------------------------------------------------------------------------
    def _heartbeat(self) -> None:
        """HEARTBEAT (modes.py: who it is and its mode) and, at the same 1 Hz, where it is and how it is."""
        ml, f = self.ml, self.flight
        flying = f is not None and not f.done
        sub = (modes.SUB_LOITER if self.holding_until is not None else modes.SUB_MISSION) if flying else \
            modes.SUB_READY
        base = ml.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (ml.MAV_MODE_FLAG_AUTO_ENABLED if flying else 0)
        self.conn.mav.heartbeat_send(ml.MAV_TYPE_SUBMARINE, ml.MAV_AUTOPILOT_GENERIC, base, modes.custom_mode(sub),
                                     ml.MAV_STATE_ACTIVE if flying else ml.MAV_STATE_STANDBY)
        heading = 0.0 if f is None or f.command is None else f.command.heading_deg
        t = self._clock()
        self.telemetry.vitals(t, heading, self.glide.speed_mps if flying else 0.0, f.depth_now() if flying else 0.0,
                              0.0)
        if not flying:
            fix = self._idle_fix()
            if fix is not None:
                self.telemetry.position(t, fix, 0.0)

    def _idle_fix(self) -> tuple[float, float] | None:
        """Where a vehicle not flying is: where its flight ended, the home of the mission it holds, where it was
        deployed, else the middle of its sea."""
        if self.flight is not None:
            return self.flight.fix
        first = self.mission[0] if self.mission else None
        if first is not None and first.command == self.ml.MAV_CMD_NAV_WAYPOINT and first.alt >= 0:
            return first.lat, first.lon
        return self.position or self.world.cell_latlon((self.world.cols // 2, self.world.rows // 2))

    def tick(self) -> None:
        now = time.monotonic()
        if now >= self.next_heartbeat:
            follow_clock(self.conn.mav)
            self._heartbeat()
            self.next_heartbeat = now + 1.0
        self.server.tick(now)
        self.fence.tick(now)
        if self.datagrams:
            self.conn.clients = self.peers.active(now)
        if self.signing_state is not None:
            self.signing_state.save(now)
        wall_dt = now - self.last_wall
        self.last_wall = now
        if self.holding_until is not None:  # at the surface: the station may be uploading a new mission
            if now >= self.holding_until and self.server.upload is None:
                self.holding_until = None
                if self.flight is not None and not self.flight.done:
                    self._next_cycle()
            return
        self._advance(wall_dt)
        f = self.flight
        if f is not None and not f.done and now >= self.next_telemetry:
            self.telemetry.position(f.t, f.fix, f.depth_now())
            self.next_telemetry = now + TELEMETRY_PERIOD

    def serve(self, until: float | None = None) -> None:
        """Run until `until` (monotonic seconds) or stop(); nothing a peer sends ends it."""
        try:
            while self.running and (until is None or time.monotonic() < until):
                try:
                    messages = (mavconn.datagram_messages(self.conn, 0.01, self.peers) if self.datagrams else
                                mavconn.stream_messages(self.conn, 0.01))
                except Exception:  # a datagram the parser chokes on
                    self.errors += 1
                    messages = []
                for msg in messages:
                    try:
                        self.handle(msg)
                    except Exception as exc:  # a message no handler foresaw: dropped, the flight goes on
                        self.errors += 1
                        self.telemetry.status(f"dropped a {msg.get_type()}: {type(exc).__name__}", self._clock(),
                                              severity=4)
                try:
                    self.tick()
                except Exception as exc:  # the flight loop: the flight stops, the vehicle stays up
                    self.errors += 1
                    if self.flight is not None and not self.flight.done:
                        self.flight.done = True
                        self.telemetry.status(f"flight stopped: {type(exc).__name__}", self._clock(), severity=3,
                                              announce=True)
        finally:
            if self.signing_state is not None:
                self.signing_state.save(time.monotonic(), every=0.0)
            self.telemetry.close()
            self.conn.close()

    def stop(self) -> None:
        """Ask serve() to return (from another thread or a signal handler)."""
        self.running = False

    @property
    def rejected(self) -> int:
        signing = getattr(self.conn.mav, "signing", None)
        return int(getattr(signing, "reject_count", 0) or 0)
