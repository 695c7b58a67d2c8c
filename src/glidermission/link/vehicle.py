"""A simulated glider on MAVLink 2: the full mission protocol, and the surfacing loop when it flies.

It keeps the mission it has until a new one is complete (atomic replace), re-requests what it misses,
drops what it did not ask for, refuses a second uploader, and survives garbage on the link.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..export.mavlink_items import MAV_CMD_DO_CHANGE_SPEED, MAV_CMD_NAV_WAYPOINT, MissionItem
from ..ocean.geo import Projection
from ..ocean.gridmap import GridMap
from ..sim.commander import ClosedLoop, Command, OpenLoop
from ..sim.flow import FlowField
from ..sim.kinematics import OUTCOMES, SURFACED, fly_cycle
from ..sim.planned import PlannedMission
from ..sim.run import Commander
from .items import item_from_message, send_item, valid_item
from .mavconn import VEHICLE_COMPONENT, VEHICLE_SYSTEM, connect, datagram_messages, mavutil

FIRST_TIMEOUT = 1.5
ITEM_TIMEOUT = 0.25
RETRIES = 5
MAX_ITEMS = 10_000
TELEMETRY_PERIOD = 0.5


@dataclass
class Upload:
    peer: tuple[int, int]
    count: int
    items: list[MissionItem] = field(default_factory=list)
    asked_at: float = 0.0
    retries: int = 0


@dataclass
class Flight:
    plan: PlannedMission
    commander: Commander
    surfacing_seqs: list[int]  # mission item of each planned waypoint (home first)
    x: float
    y: float
    t: float = 0.0
    cycles: int = 0
    command: Command | None = None
    samples: np.ndarray | None = None
    outcome: int = SURFACED
    fix: tuple[float, float] = (0.0, 0.0)
    done: bool = False


def plan_from_items(items: list[MissionItem], projection: Projection, cell: float) -> tuple[PlannedMission, list[int]]:
    """Read the glider encoding back into waypoints: deepest point (alt −h, p4 heading), then the surfacing."""
    speed = 0.3
    lats, lons, seqs, dives, headings = [items[0].lat], [items[0].lon], [0], [], []
    apex = None
    for item in items[1:]:
        if item.command == MAV_CMD_DO_CHANGE_SPEED and item.params[1] > 0:
            speed = float(item.params[1])
        elif item.command == MAV_CMD_NAV_WAYPOINT and item.alt < 0:
            apex = item
        elif item.command == MAV_CMD_NAV_WAYPOINT:
            dives.append(-apex.alt if apex is not None else 0.0)
            headings.append(apex.params[3] if apex is not None and math.isfinite(apex.params[3]) else math.nan)
            lats.append(item.lat)
            lons.append(item.lon)
            seqs.append(item.seq)
            apex = None
    x, y = projection.forward(np.array(lons), np.array(lats))
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    length = np.hypot(np.diff(x), np.diff(y))
    dive = np.array(dives + [0.0])
    with np.errstate(invalid="ignore", divide="ignore"):
        ratios = np.where(length > 0, dive[:-1] / length, np.nan)
    ratio = float(np.nanmedian(ratios)) if np.isfinite(ratios).any() else 0.2
    course = np.degrees(np.arctan2(np.diff(x), np.diff(y))) % 360.0
    heading = np.array(headings + [0.0])
    heading[:-1] = np.where(np.isfinite(heading[:-1]), heading[:-1], course)
    plan = PlannedMission(x_m=x, y_m=y, lat=np.array(lats), lon=np.array(lons), dive_depth_m=dive,
                          heading_deg=heading, eta_s=np.zeros(len(x)), speed_mps=speed, glide_ratio=ratio,
                          max_depth_m=float(dive.max()) if dive.size else 0.0, bottom_clearance_m=10.0,
                          travel_time_s=float(length.sum() / speed), cell_size_m=cell, crs=projection.text,
                          start_time="", inputs={}, source=Path("."), trajectory={})
    return plan, seqs


class SimulatedGlider:
    def __init__(self, url: str, world: GridMap, speedup: float = 1.0, key: bytes | None = None,
                 log_path: Path | None = None, dt: float = 10.0, mode: str = "closed-loop"):
        mu = mavutil()
        self.ml = mu.mavlink
        self.conn = connect(url, VEHICLE_SYSTEM, VEHICLE_COMPONENT, key)
        self.world = world
        self.flow = FlowField.from_grid(world)
        self.projection = Projection(world.crs) if world.crs else None
        self.speedup = speedup
        self.dt = dt
        self.mode = mode
        self.mission: list[MissionItem] = []
        self.upload: Upload | None = None
        self.completed: tuple[tuple[int, int], int] | None = None
        self.flight: Flight | None = None
        self.next_heartbeat = 0.0
        self.next_telemetry = 0.0
        self.last_wall = time.monotonic()
        self.errors = 0
        self.running = True
        self.log = None
        if log_path is not None:
            from ..record.mcap_log import McapLog

            self.log = McapLog(log_path)
            for topic, schema in (("/vehicle/fixes", "foxglove.LocationFix"), ("/vehicle/status", "foxglove.Log"),
                                  ("/vehicle/commands", "glidermission.Command")):
                self.log.topic(topic, schema)

    # ---- sending: a listening pymavlink link writes to every peer it has heard; each reply names its target ----
    def _send(self, build) -> None:
        build(self.conn.mav)

    def status(self, text: str, severity: int = 6) -> None:
        self._send(lambda mav: mav.statustext_send(severity, text[:50].encode()))
        if self.log is not None:
            from ..record.mcap_log import stamp

            ns = int(self.flight.t * 1e9) if self.flight else 0
            self.log.write("/vehicle/status", ns, {"timestamp": stamp(ns), "level": 2 if severity >= 6 else 3,
                                                   "message": text, "name": "vehicle", "file": "", "line": 0})

    # ---- the mission protocol ----------------------------------------------------------------------------
    def _ack(self, peer: tuple[int, int], result: int) -> None:
        self._send(lambda mav: mav.mission_ack_send(peer[0], peer[1], result, 0))

    def _request(self, copies: int = 1) -> None:
        up = self.upload
        seq = len(up.items)
        for _ in range(copies):
            self._send(lambda mav: mav.mission_request_int_send(up.peer[0], up.peer[1], seq, 0))
        up.asked_at = time.monotonic()

    def _on_count(self, msg: Any, peer: tuple[int, int]) -> None:
        count = int(msg.count)
        if self.upload is not None and self.upload.peer != peer:
            self._ack(peer, self.ml.MAV_MISSION_DENIED)
            return
        if self.upload is not None and self.upload.count == count:
            self._request()  # a repeated or late MISSION_COUNT: ask again for what we need
            return
        if count == 0:
            self.mission = []
            self.upload = None
            self._ack(peer, self.ml.MAV_MISSION_ACCEPTED)
            return
        if count > MAX_ITEMS:
            self._ack(peer, self.ml.MAV_MISSION_NO_SPACE)
            return
        self.upload = Upload(peer=peer, count=count)
        self._request()

    def _on_item(self, msg: Any, peer: tuple[int, int]) -> None:
        up = self.upload
        seq = int(msg.seq)
        if up is None or up.peer != peer:
            done = self.completed
            if done is not None and done[0] == peer and seq == done[1] - 1:
                self._ack(peer, self.ml.MAV_MISSION_ACCEPTED)  # our final ACK was lost
            return
        if seq != len(up.items):
            self._request()  # out of order or repeated: drop it and ask for the one we need
            return
        item = item_from_message(msg)
        if not valid_item(item):
            self.upload = None
            self._ack(peer, self.ml.MAV_MISSION_UNSUPPORTED_FRAME if item.frame not in (0, 2, 3, 10)
                      else self.ml.MAV_MISSION_INVALID)
            return
        up.items.append(item)
        up.retries = 0
        if len(up.items) < up.count:
            self._request()
            return
        self.mission = up.items  # the new mission replaces the old one only now, whole
        self.upload = None
        self.completed = (peer, up.count)
        self._ack(peer, self.ml.MAV_MISSION_ACCEPTED)
        self.status(f"mission of {len(self.mission)} items accepted")

    def _on_request(self, msg: Any, as_int: bool) -> None:
        seq = int(msg.seq)
        if not 0 <= seq < len(self.mission):
            return
        item = self.mission[seq]
        peer = (msg.get_srcSystem(), msg.get_srcComponent())
        if as_int:
            self._send(lambda mav: send_item(mav, peer, item))
        else:
            self._send(lambda mav: mav.mission_item_send(
                peer[0], peer[1], item.seq, item.frame, item.command, item.current, item.autocontinue, *item.params,
                item.lat, item.lon, item.alt, 0))

    def _on_command(self, msg: Any, peer: tuple[int, int]) -> None:
        ml = self.ml
        if msg.command != ml.MAV_CMD_MISSION_START:
            self._send(lambda mav: mav.command_ack_send(msg.command, ml.MAV_RESULT_UNSUPPORTED, 0, 0, *peer))
            return
        ok = self.projection is not None and any(it.command == MAV_CMD_NAV_WAYPOINT for it in self.mission[1:])
        result = ml.MAV_RESULT_ACCEPTED if ok else ml.MAV_RESULT_DENIED
        self._send(lambda mav: mav.command_ack_send(ml.MAV_CMD_MISSION_START, result, 0, 0, *peer))
        if ok:
            self._start_flight()

    def handle(self, msg: Any) -> None:
        kind = msg.get_type()
        if kind == "BAD_DATA":
            return
        peer = (msg.get_srcSystem(), msg.get_srcComponent())
        if peer[0] == VEHICLE_SYSTEM and peer[1] == VEHICLE_COMPONENT:
            return  # our own echo
        target = getattr(msg, "target_system", 0)
        if target not in (0, VEHICLE_SYSTEM):
            return  # for another system
        if getattr(msg, "mission_type", 0) != 0 and kind.startswith("MISSION"):  # fences and rally points
            return
        if kind == "MISSION_COUNT":
            self._on_count(msg, peer)
        elif kind in ("MISSION_ITEM_INT", "MISSION_ITEM"):
            self._on_item(msg, peer)
        elif kind == "MISSION_REQUEST_LIST":
            n = len(self.mission)
            self._send(lambda mav: mav.mission_count_send(peer[0], peer[1], n, 0))
        elif kind in ("MISSION_REQUEST_INT", "MISSION_REQUEST"):
            if self.upload is None or self.upload.peer != peer:
                self._on_request(msg, kind == "MISSION_REQUEST_INT")
        elif kind == "MISSION_CLEAR_ALL":
            if self.upload is not None and self.upload.peer != peer:
                self._ack(peer, self.ml.MAV_MISSION_DENIED)
            else:
                self.mission = []
                self._ack(peer, self.ml.MAV_MISSION_ACCEPTED)
        elif kind == "COMMAND_LONG":
            self._on_command(msg, peer)

    # ---- flying --------------------------------------------------------------------------------------------
    def _start_flight(self) -> None:
        plan, seqs = plan_from_items(self.mission, self.projection, self.world.cell_size_m)
        commander = (ClosedLoop(plan, self.flow, acceptance_m=0.5 * plan.cell_size_m) if self.mode == "closed-loop"
                     else OpenLoop(plan))
        self.flight = Flight(plan=plan, commander=commander, surfacing_seqs=seqs, x=float(plan.x_m[0]),
                             y=float(plan.y_m[0]), fix=(float(plan.lat[0]), float(plan.lon[0])))
        self.status(f"mission started: {len(plan) - 1} waypoints, {self.mode}")
        self._next_cycle()

    def _latlon(self, x: float, y: float) -> tuple[float, float]:
        lat, lon = self.projection.latlon([x], [y])
        return float(lat[0]), float(lon[0])

    def _next_cycle(self) -> None:
        f = self.flight
        f.command = f.commander.issue(f.cycles, f.x, f.y, f.t)
        if f.command is None:
            f.done = True
            last = len(self.mission) - 1
            self._send(lambda mav: mav.mission_current_send(last, len(self.mission), 5, 0))
            reason = getattr(f.commander, "stopped_because", None)
            self.status(f"mission stopped: {reason}" if reason else "mission complete", severity=3 if reason else 6)
            return
        c = f.command
        flow = self.flow
        f.samples, f.outcome = fly_cycle(flow.u, flow.v, flow.times_s, flow.depths_m, flow.x0, flow.y0, flow.cell,
                                         flow.depth, f.x, f.y, f.t, math.radians(c.heading_deg), c.dive_depth_m,
                                         f.plan.glide_ratio, f.plan.speed_mps, self.dt, 30 * 86400.0)
        if self.log is not None:
            from ..record.mcap_log import stamp

            ns = int(f.t * 1e9)
            self.log.write("/vehicle/commands", ns, {
                "timestamp": stamp(ns), "waypoint": f.cycles, "target": c.target, "heading_deg": c.heading_deg,
                "dive_depth_m": c.dive_depth_m, "eta_s": f.t, "latitude": f.fix[0], "longitude": f.fix[1]})

    def _advance(self, wall_dt: float) -> None:
        f = self.flight
        if f is None or f.done:
            return
        f.t += wall_dt * self.speedup
        end = f.samples[-1]
        if f.t < end[0]:
            return
        f.x, f.y, f.t = float(end[1]), float(end[2]), float(end[0])
        f.cycles += 1
        if f.outcome != SURFACED:
            f.done = True
            self.status(f"{OUTCOMES[f.outcome]} in cycle {f.cycles}", severity=2)
            return
        j = f.command.target
        f.fix = self._latlon(f.x, f.y)
        error = math.hypot(f.x - f.plan.x_m[j], f.y - f.plan.y_m[j])
        self._send_position(depth=0.0)
        seq = f.surfacing_seqs[j]
        self._send(lambda mav: mav.mission_item_reached_send(seq))
        nxt = min(seq + 1, len(self.mission) - 1)
        self._send(lambda mav: mav.mission_current_send(nxt, len(self.mission), 2, 0))
        self.status(f"surfaced for wp {j}/{len(f.plan) - 1} err {error:.0f} m")
        if self.log is not None:
            from ..record.mcap_log import stamp

            ns = int(f.t * 1e9)
            self.log.write("/vehicle/fixes", ns, {"timestamp": stamp(ns), "frame_id": "wgs84", "latitude": f.fix[0],
                                                  "longitude": f.fix[1], "altitude": 0.0,
                                                  "position_covariance": [0.0] * 9, "position_covariance_type": 0})
        self._next_cycle()

    def _depth_now(self) -> float:
        f = self.flight
        if f is None or f.done or f.samples is None:
            return 0.0
        return float(np.interp(f.t, f.samples[:, 0], f.samples[:, 3]))

    def _send_position(self, depth: float) -> None:
        f = self.flight
        lat, lon = f.fix  # under water there is no new fix: the last one stands
        t_ms = int(f.t * 1000) & 0xFFFFFFFF
        self._send(lambda mav: mav.global_position_int_send(
            t_ms, int(lat * 1e7), int(lon * 1e7), int(-depth * 1000), int(-depth * 1000), 0, 0, 0, 65535))
        fix_type = 3 if depth <= 0.0 else 0
        self._send(lambda mav: mav.gps_raw_int_send(t_ms * 1000, fix_type, int(lat * 1e7), int(lon * 1e7),
                                                        int(-depth * 1000), 65535, 65535, 0, 65535,
                                                        10 if fix_type else 0))

    # ---- the loop ---------------------------------------------------------------------------------------------
    def tick(self) -> None:
        now = time.monotonic()
        if now >= self.next_heartbeat:
            status = self.ml.MAV_STATE_ACTIVE if self.flight and not self.flight.done else self.ml.MAV_STATE_STANDBY
            self._send(lambda mav: mav.heartbeat_send(self.ml.MAV_TYPE_SUBMARINE,
                                                           self.ml.MAV_AUTOPILOT_ARDUPILOTMEGA, 0, 0, status))
            self.next_heartbeat = now + 1.0
        up = self.upload
        if up is not None and now - up.asked_at > (FIRST_TIMEOUT if not up.items else ITEM_TIMEOUT):
            up.retries += 1
            if up.retries > RETRIES:
                self.upload = None  # abandoned: the old mission stays
                self._ack(up.peer, self.ml.MAV_MISSION_OPERATION_CANCELLED)
            else:
                self._request(copies=2)  # silence means a loss: ask twice, either copy will do
        wall_dt = now - self.last_wall
        self.last_wall = now
        self._advance(wall_dt)
        if self.flight is not None and not self.flight.done and now >= self.next_telemetry:
            self._send_position(self._depth_now())
            self.next_telemetry = now + TELEMETRY_PERIOD

    def serve(self, until: float | None = None) -> None:
        """Run until `until` (monotonic seconds) or forever; KeyboardInterrupt ends it cleanly."""
        try:
            while self.running and (until is None or time.monotonic() < until):
                try:
                    for msg in datagram_messages(self.conn, 0.01):
                        self.handle(msg)
                except Exception:  # a hostile or broken peer must never stop the vehicle
                    self.errors += 1
                self.tick()
        finally:
            if self.log is not None:
                self.log.finish()
            self.conn.close()

    def stop(self) -> None:
        """Ask serve() to return (from another thread or a signal handler)."""
        self.running = False

    @property
    def rejected(self) -> int:
        signing = getattr(self.conn.mav, "signing", None)
        return int(getattr(signing, "reject_count", 0) or 0)
