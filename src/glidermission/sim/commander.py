"""Who decides the next glide cycle at each surfacing: the plan as written, a closed-loop pilot, or a replay."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..plan.velocity import compass_deg, through_water_heading
from ..travel.mission import Mission
from .flow import FlowField
from .kinematics import current_at


@dataclass(frozen=True)
class Command:
    """What the vehicle is told at a surfacing: hold this heading, dive this deep, heading for that waypoint."""

    heading_deg: float
    dive_depth_m: float
    target: int
    note: str = ""


class OpenLoop:
    """Issue exactly the planned commands, one per surfacing, whatever the vehicle's position."""

    def __init__(self, mission: Mission):
        self.waypoints = mission.waypoints

    def issue(self, k: int, x: float, y: float, t: float) -> Command | None:
        w = self.waypoints
        if k >= len(w) - 1:
            return None
        return Command(float(w.heading_deg[k]), float(w.dive_depth_m[k]), k + 1)


class Replay:
    """Issue recorded commands in order: the commands are the single source of truth of a run."""

    def __init__(self, commands: list[Command]):
        self.commands = commands

    def issue(self, k: int, x: float, y: float, t: float) -> Command | None:
        return self.commands[k] if k < len(self.commands) else None


class ClosedLoop:
    """From the actual fix, steer for the next waypoint through the forecast current (the velocity triangle),
    with a dive that clears the forecast seabed along the new track and is never shallower than the vehicle's
    minimum dive depth; skip waypoints already passed."""

    def __init__(self, mission: Mission, forecast: FlowField, acceptance_m: float, max_surfacings: int | None = None):
        self.plan = mission.waypoints
        self.glide = mission.glide
        self.forecast = forecast
        self.acceptance = acceptance_m
        self.target = 1
        self.max_surfacings = max_surfacings or 5 * len(self.plan) + 20
        self.stopped_because: str | None = None

    def _passed(self, j: int, x: float, y: float) -> bool:
        p = self.plan
        if math.hypot(x - p.x_m[j], y - p.y_m[j]) <= self.acceptance:
            return True
        if j + 1 >= len(p):
            return False
        ax, ay = p.x_m[j + 1] - p.x_m[j], p.y_m[j + 1] - p.y_m[j]
        return (x - p.x_m[j]) * ax + (y - p.y_m[j]) * ay > 0.0

    def safe_depth(self, x0: float, y0: float, x1: float, y1: float) -> float:
        """min(λ, shallowest forecast water the straight track passes over or touches − clearance)."""
        f = self.forecast
        n = max(2, int(math.hypot(x1 - x0, y1 - y0) / (f.cell / 8)) + 2)
        s = np.linspace(0.0, 1.0, n)
        px, py = x0 + s * (x1 - x0), y0 + s * (y1 - y0)
        ny, nx = f.depth.shape
        shallowest = np.inf
        for ox in (-1e-6, 1e-6):
            for oy in (-1e-6, 1e-6):
                cx = np.clip(np.floor((px - f.x0) / f.cell + 0.5 + ox).astype(int), 0, nx - 1)
                cy = np.clip(np.floor((py - f.y0) / f.cell + 0.5 + oy).astype(int), 0, ny - 1)
                shallowest = min(shallowest, float(f.depth[cy, cx].min()))
        return min(self.glide.max_depth_m, shallowest - self.glide.bottom_clearance_m)

    def issue(self, k: int, x: float, y: float, t: float) -> Command | None:
        p = self.plan
        if k >= self.max_surfacings:
            self.stopped_because = f"gave up after {k} surfacings without reaching the goal"
            return None
        while self.target < len(p) - 1 and self._passed(self.target, x, y):
            self.target += 1
        j = self.target
        if j == len(p) - 1 and math.hypot(x - p.x_m[j], y - p.y_m[j]) <= self.acceptance:
            return None
        dx, dy = p.x_m[j] - x, p.y_m[j] - y
        distance = math.hypot(dx, dy)
        ex, ey = dx / distance, dy / distance
        f = self.forecast
        cu, cv = current_at(f.u, f.v, f.times_s, f.depths_m, f.x0, f.y0, f.cell, x, y, 0.0, t, f.scale)
        note = ""
        try:
            heading = through_water_heading(cu, cv, ex, ey, self.glide.speed_mps)
        except ValueError:
            heading = compass_deg(ex, ey)
            note = "current stronger than the vehicle across the track; heading straight for the waypoint"
        limit = self.safe_depth(x, y, p.x_m[j], p.y_m[j])
        dive = min(max(self.glide.glide_ratio * distance, self.glide.min_dive_depth_m), limit)
        if dive <= 0:
            self.stopped_because = f"no safe dive toward waypoint {j}: the forecast seabed is too shallow"
            return None
        return Command(heading, dive, j, note)
