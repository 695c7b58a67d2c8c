"""Who decides the next glide cycle at each surfacing: the plan as written, a closed-loop pilot, or a replay."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..ocean.flow import FlowField
from ..ocean.sample import current_at
from ..travel.glide import BEACHED, LEFT_GRID, glide_through
from ..travel.mission import Mission, Waypoints
from ..travel.steer import first_guess, landing, seabed_under, solve_cycle


@dataclass(frozen=True)
class Command:
    """What the vehicle is told at a surfacing: hold this heading, dive this deep, heading for that waypoint."""

    heading_deg: float
    dive_depth_m: float
    target: int
    note: str = ""
    target_xy: tuple[float, float] | None = None  # where the target lies (a re-planned route's own waypoint)
    expect_xy: tuple[float, float] | None = None  # where it surfaces in the issuer's currents (None: at the target)
    surfaces: bool = True  # the cycle ends at the surface (else at the climb depth: a yo, no fix)
    surface_s: float = 0.0  # then time at the surface, drifting, before the next cycle


def _ending(w: Waypoints, j: int) -> tuple[bool, float]:
    """How a cycle bound for waypoint j ends: at the surface (and for how long) or at a yo's top."""
    return bool(w.surfaced[j]), float(w.dwell_s[j]) if j < len(w) - 1 else 0.0


class OpenLoop:
    """Issue exactly the planned commands, one per surfacing, whatever the vehicle's position."""

    stopped_because: str | None = None  # it never gives up

    def __init__(self, mission: Mission):
        self.waypoints = mission.waypoints

    def retarget(self, j: int) -> bool:
        """The planned commands go by cycle, not by target: it cannot make for another waypoint."""
        return False

    def issue(self, k: int, x: float, y: float, t: float) -> Command | None:
        """The planned command of cycle k."""
        w = self.waypoints
        if k >= len(w) - 1:
            return None
        surfaces, dwell = _ending(w, k + 1)
        return Command(float(w.heading_deg[k]), float(w.dive_depth_m[k]), k + 1,
                       target_xy=(float(w.x_m[k + 1]), float(w.y_m[k + 1])), surfaces=surfaces, surface_s=dwell)


class Replay:
    """Issue recorded commands in order: the commands are the single source of truth of a run."""

    stopped_because: str | None = None  # it stops where the recording does

    def __init__(self, commands: list[Command]):
        self.commands = commands

    def retarget(self, j: int) -> bool:
        """A replay re-issues what was issued: it cannot make for another waypoint."""
        return False

    def issue(self, k: int, x: float, y: float, t: float) -> Command | None:
        """The recorded command of cycle k."""
        return self.commands[k] if k < len(self.commands) else None


MAX_WIDEN = 30  # cells
REJOIN_AHEAD = 8  # waypoints a pilot pushed off the route considers rejoining it at


class ClosedLoop:
    """From the actual fix, re-solve the heading problem toward the next waypoint in the forecast (the same
    shooting as the plan's), with a dive whose flown V clears the forecast seabed and is never shallower than
    the vehicle's minimum dive depth; skip waypoints already passed."""

    def __init__(self, mission: Mission, forecast: FlowField, acceptance_m: float, max_surfacings: int | None = None):
        self.plan = mission.waypoints
        self.glide = mission.glide
        self.forecast = forecast
        self.free = np.where(forecast.depth > 0, 1e9, -1.0)  # the solve flies free; the V is checked after
        self.acceptance = acceptance_m
        self.scheduled = not bool(mission.waypoints.surfaced.all())  # yos between surfacings
        self.target = 1
        self.max_surfacings = max_surfacings or 5 * len(self.plan) + 20
        self.stopped_because: str | None = None
        self.expected: tuple[float, float] | None = None  # where the forecast said the last cycle would surface
        self.widen = 0  # cells either side of the forecast track whose seabed a dive must clear
        self.up = True  # at the surface (with a fix), or at a yo's top (dead reckoning)

    def _passed(self, j: int, x: float, y: float, near: bool = True) -> bool:
        """Waypoint j is behind: `near` it (the one the last cycle made for), or beyond it along the route."""
        p = self.plan
        if (near or p.kind[j] == "via") and math.hypot(x - p.x_m[j], y - p.y_m[j]) <= self.acceptance:
            return True
        if j + 1 >= len(p) or p.kind[j] == "via":  # a via point is reached, never passed by
            return False
        ax, ay = p.x_m[j + 1] - p.x_m[j], p.y_m[j + 1] - p.y_m[j]
        return (x - p.x_m[j]) * ax + (y - p.y_m[j]) * ay > 0.0

    def _rejoin(self, x: float, y: float, t: float) -> int:
        """Pushed off the route, rejoin it where it is soonest done: of the next few waypoints, the one that
        minimises the time to reach it (at the ground speed the forecast current at the fix allows toward it)
        plus the plan's time from it to the goal."""
        p, f, vg = self.plan, self.forecast, self.glide.speed_mps
        cu, cv = current_at(f.u, f.v, f.times_s, f.depths_m, f.x0, f.y0, f.cell, x, y, 0.0, t, f.scale)
        best, best_cost = self.target, math.inf
        for j in range(self.target, min(self.target + REJOIN_AHEAD, len(p))):
            if j > self.target and p.kind[j - 1] == "via":
                break  # never beyond a via point not yet reached
            dx, dy = p.x_m[j] - x, p.y_m[j] - y
            distance = math.hypot(dx, dy)
            if distance < 1e-6:
                return j
            if j > self.target and not self._open_water(x, y, float(p.x_m[j]), float(p.y_m[j])):
                continue
            along = (cu * dx + cv * dy) / distance
            disc = along * along - (cu * cu + cv * cv) + vg * vg
            speed = along + math.sqrt(disc) if disc >= 0 else -1.0
            if speed <= 0.05 * vg:
                continue
            cost = distance / speed + (p.eta_s[-1] - p.eta_s[j])
            if cost < best_cost:
                best, best_cost = j, cost
        return best

    def _open_water(self, x0: float, y0: float, x1: float, y1: float) -> bool:
        """No land on the straight line between two points (sampled every quarter cell)."""
        n = max(2, int(math.hypot(x1 - x0, y1 - y0) / (0.25 * self.forecast.cell)) + 2)
        s = np.linspace(0.0, 1.0, n)
        line = np.stack([np.zeros(n), x0 + s * (x1 - x0), y0 + s * (y1 - y0), np.zeros(n)], axis=1)
        return bool(np.isfinite(seabed_under(self.forecast, line)).all())

    def _room(self, x: float, y: float) -> float:
        """Water under the fix less the clearance (the altimeter takes care of what lies ahead)."""
        here = np.array([[0.0, x, y, 0.0]])
        return float(seabed_under(self.forecast, here).min()) - self.glide.bottom_clearance_m

    def _tops(self, j: int) -> tuple[float, float]:
        """The depths a cycle from here to waypoint j starts and ends at: 0 at the surface, else a yo's top."""
        top = self.glide.climb_depth_m
        return 0.0 if self.up else top, 0.0 if self.plan.surfaced[j] else top

    def retarget(self, j: int) -> bool:
        """Make for waypoint j from the next surfacing on."""
        self.target = j
        return True

    def issue(self, k: int, x: float, y: float, t: float) -> Command | None:
        p, g = self.plan, self.glide
        if k >= self.max_surfacings:
            self.stopped_because = f"gave up after {k} surfacings without reaching the goal"
            return None
        aimed = self.target  # on a schedule, near a later surfacing is not past it (cycles may be shorter than the
        while self.target < len(p) - 1 and self._passed(  # acceptance): the vehicle must come up there
                self.target, x, y, near=self.target == aimed or not (self.scheduled and p.surfaced[self.target])):
            self.target += 1
        j = self.target
        if math.hypot(x - p.x_m[j - 1], y - p.y_m[j - 1]) > self.forecast.cell:  # off the route: rejoin it
            self.target = j = self._rejoin(x, y, t)
        if j == len(p) - 1 and math.hypot(x - p.x_m[j], y - p.y_m[j]) <= self.acceptance:
            return None
        if self.expected is not None:  # as far off as the forecast was last time, it may be again
            off = math.hypot(x - self.expected[0], y - self.expected[1])
            cells = off / self.forecast.cell
            self.widen = 0 if cells < 0.05 else int(min(MAX_WIDEN, 1 + math.ceil(cells)))
        def solve(tx: float, ty: float):
            return solve_cycle(self.forecast, self.free, x, y, t, tx, ty, g.speed_mps, g.glide_ratio, g.water_frame,
                               tops=self._tops(j))
        cycle = solve(float(p.x_m[j]), float(p.y_m[j]))
        while cycle.outcome == 0 and cycle.dive_m < g.min_dive_depth_m and j < len(p) - 1:
            j += 1  # too close for a cycle of the minimum dive: on to the next waypoint
            self.target = j
            cycle = solve(float(p.x_m[j]), float(p.y_m[j]))
        tx, ty = float(p.x_m[j]), float(p.y_m[j])
        note = ""
        for _ in range(5):  # aim short of the waypoint while no cycle toward it can glide
            if cycle.outcome == 0:
                room = float(seabed_under(self.forecast, cycle.track, self.widen).min()) - g.bottom_clearance_m
                dive = min(cycle.dive_m, g.max_depth_m, room)  # shallower: a shorter cycle, then steer again
                if dive >= g.min_dive_depth_m or cycle.dive_m < g.min_dive_depth_m:
                    if dive < cycle.dive_m:
                        note = "the forecast seabed or the deepest dive allowed is in the way: a shorter cycle"
                    break
            tx, ty = (x + tx) / 2.0, (y + ty) / 2.0
            cycle = solve(tx, ty)
        else:  # no cycle surfaces in the forecast (against the current, or across land): the velocity triangle
            heading, length = first_guess(self.forecast, x, y, t, float(p.x_m[j]), float(p.y_m[j]), g.speed_mps,
                                          g.water_frame)
            room = self._room(x, y)
            dive = min(g.glide_ratio * length, g.max_depth_m, room)
            if room < g.min_dive_depth_m:
                self.stopped_because = f"no glide cycle toward waypoint {j}: the forecast seabed is too shallow here"
                return None
            dive = max(dive, g.min_dive_depth_m)
            track, code = glide_through(self.forecast, self.free, x, y, t, heading, dive, ratio=g.glide_ratio,
                                        vg=g.speed_mps, water=g.water_frame, dt=60.0, max_time=30 * 86400.0)
            if code in (BEACHED, LEFT_GRID):
                self.stopped_because = f"no glide cycle toward waypoint {j} stays in water in the forecast"
                return None
            self.expected = None  # a guess, not a solved cycle: no measure of the forecast's error next time
            self.up, dwell = _ending(p, j)
            return Command(math.degrees(heading) % 360.0, dive, j,
                           "no cycle reaches the waypoint in the forecast: steering by the velocity triangle",
                           (float(p.x_m[j]), float(p.y_m[j])), (float(track[-1, 1]), float(track[-1, 2])),
                           surfaces=self.up, surface_s=dwell)
        dive = max(dive, g.min_dive_depth_m)  # the shallowest dive worth gliding: overshoot, and steer again
        if dive == cycle.dive_m:
            self.expected = (float(cycle.track[-1, 1]), float(cycle.track[-1, 2]))
        else:  # a shorter (or longer) V than the solved one comes up elsewhere in the forecast
            self.expected = landing(self.forecast, self.free, x, y, t, cycle.heading_deg, dive, g.speed_mps,
                                    g.glide_ratio, g.water_frame, self._tops(j))
        self.up, dwell = _ending(p, j)
        return Command(cycle.heading_deg, dive, j, note, (float(p.x_m[j]), float(p.y_m[j])), self.expected,
                       surfaces=self.up, surface_s=dwell)
