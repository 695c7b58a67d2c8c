"""Flying an uploaded mission: the surfacing loop of sim/, paced by the wall clock and a speed-up."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..export.mavlink_items import MissionItem, mission_from_items
from ..ocean.flow import FlowField
from ..sim.commander import ClosedLoop, Command, OpenLoop
from ..sim.run import Commander
from ..travel.glide import OUTCOMES, SURFACED, drift_at_surface, glide_through
from ..travel.mission import GlideSettings

MODES = ("closed-loop", "open-loop")
MAX_CYCLE_S = 30 * 86400.0


@dataclass(frozen=True)
class Surfaced:
    """The vehicle came up: where, against which planned waypoint, and the mission item it reached."""

    waypoint: int
    of: int
    item: int
    lat: float
    lon: float
    error_m: float
    underwater: bool = False  # a yo's top: reached by dead reckoning, no fix


class Flight:
    """One mission in the air: the commander issues a cycle at each surfacing, glide_through flies it."""

    def __init__(self, items: list[MissionItem], glide: GlideSettings, world: FlowField, crs: str, mode: str,
                 dt: float, resume: Flight | None = None, position: tuple[float, float] | None = None):
        """A new flight from the mission's home (or `position`, where the vehicle is, when the mission has none), or
        from where `resume` (a flight at the surface) is, on its clock."""
        from ..ocean.geo import Projection

        here = resume.fix if resume is not None else position
        self.mission, self.surfacing_items = mission_from_items(items, glide, crs, here)
        self.projection = Projection(crs)
        self.world = world
        self.dt = dt
        w = self.mission.waypoints
        self.commander: Commander = (ClosedLoop(self.mission, world, acceptance_m=0.5 * world.cell)
                                     if mode == "closed-loop" else OpenLoop(self.mission))
        self.x, self.y, self.t = float(w.x_m[0]), float(w.y_m[0]), 0.0
        self.fix = (float(w.lat[0]), float(w.lon[0]))
        self.cycles = 0
        if resume is not None:
            self.x, self.y, self.t, self.fix, self.cycles = resume.x, resume.y, resume.t, resume.fix, resume.cycles
        self.command: Command | None = None
        self.samples: np.ndarray | None = None
        self.outcome = SURFACED
        self.done = False
        self.stopped_because: str | None = None
        self.up = True  # at the surface with a fix, or at a yo's top (dead reckoning)
        self.reckoned = (self.x, self.y)

    @property
    def waypoints(self) -> int:
        return len(self.mission.waypoints) - 1

    def set_current(self, seq: int) -> bool:
        """MISSION_SET_CURRENT: make for the first surfacing at or after item seq; False if there is none."""
        later = [j for j, item in enumerate(self.surfacing_items) if item >= seq and j > 0]
        return bool(later) and self.commander.retarget(later[0])

    def next_cycle(self) -> Command | None:
        """The command for the cycle from here, flown ahead of time; None when the mission is over."""
        self.command = self.commander.issue(self.cycles, *((self.x, self.y) if self.up else self.reckoned), self.t)
        if self.command is None:
            self.done = True
            self.stopped_because = self.commander.stopped_because
            return None
        c, f, g = self.command, self.world, self.mission.glide
        self.samples, self.outcome = glide_through(f, f.depth, self.x, self.y, self.t, math.radians(c.heading_deg),
                                                   c.dive_depth_m, ratio=g.glide_ratio, vg=g.speed_mps,
                                                   water=g.water_frame, dt=self.dt, max_time=MAX_CYCLE_S,
                                                   altitude=g.bottom_clearance_m,
                                                   tops=(0.0 if self.up else g.climb_depth_m,
                                                         0.0 if c.surfaces else g.climb_depth_m))
        if self.outcome == SURFACED and c.surfaces and c.surface_s > 0:  # the fix and the call, drifting
            end = self.samples[-1]
            self.samples = np.concatenate([self.samples, drift_at_surface(f, end[1], end[2], end[0], c.surface_s)[1:]])
        return self.command

    def depth_now(self) -> float:
        if self.done or self.samples is None:
            return 0.0
        return float(np.interp(self.t, self.samples[:, 0], self.samples[:, 3]))

    def advance(self, seconds: float) -> Surfaced | str | None:
        """Move the clock on; a Surfaced at the end of a cycle, the outcome's name when it ended otherwise."""
        if self.done or self.samples is None:
            return None
        self.t += seconds
        end = self.samples[-1]
        if self.t < end[0]:
            return None
        self.x, self.y, self.t = float(end[1]), float(end[2]), float(end[0])
        self.cycles += 1
        if self.outcome != SURFACED:
            self.done = True
            return f"{OUTCOMES[self.outcome]} in cycle {self.cycles}"
        c = self.command
        j, w = c.target, self.mission.waypoints
        self.up, self.reckoned = c.surfaces, c.expect_xy or c.target_xy or (float(w.x_m[j]), float(w.y_m[j]))
        if self.up:
            lat, lon = self.projection.latlon([self.x], [self.y])
            self.fix = (float(lat[0]), float(lon[0]))
        return Surfaced(waypoint=j, of=self.waypoints, item=self.surfacing_items[j], lat=self.fix[0],
                        lon=self.fix[1], error_m=math.hypot(self.x - w.x_m[j], self.y - w.y_m[j]),
                        underwater=not self.up)
