"""The surfacing loop: fix, command, one glide cycle through the truth currents, repeat."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..ocean.flow import FlowField
from ..travel.glide import OUTCOMES, SURFACED, drift_at_surface, glide_through
from ..travel.mission import Mission
from .commander import Command


@dataclass(frozen=True)
class Surfacing:
    """One surfacing: where the vehicle came up, where the command meant it to (the waypoint, or short of it
    when the dive was cut), and the command it got."""

    index: int
    t_s: float
    x_m: float
    y_m: float
    planned_index: int
    planned_xy: tuple[float, float]
    error_m: float
    command: Command | None
    events: tuple[str, ...] = ()
    surfaced: bool = True  # else the top of a yo: no fix, the commander dead reckons


@dataclass(frozen=True)
class Trace:
    """The flown 3-D track (z positive down)."""

    t_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    z_m: np.ndarray


@dataclass(frozen=True)
class SimEvent:
    """Something on a run a reviewer must see: the vehicle stopped, grounded, beached or left the grid."""

    t_s: float
    kind: str  # "stopped", or a glide outcome (travel.glide.OUTCOMES)
    message: str
    x_m: float
    y_m: float
    z_m: float = 0.0


@dataclass(frozen=True)
class SimRun:
    """What a simulated run did: every surfacing, the track, the commands issued and the events."""
    surfacings: list[Surfacing]
    trace: Trace
    arrived: bool
    final_error_m: float
    duration_s: float
    outcome: str
    events: tuple[SimEvent, ...] = ()


class Commander(Protocol):
    """What issues the heading and dive at each surfacing: the plan open loop, or a pilot steering from each fix."""

    stopped_because: str | None  # why it issued nothing more before the goal (None: it did not give up)

    def issue(self, k: int, x: float, y: float, t: float) -> Command | None: ...

    def retarget(self, j: int) -> bool: ...


def fly(mission: Mission, truth: FlowField, commander: Commander, dt: float = 10.0,
        arrival_m: float | None = None, progress: Callable[[int, float], None] | None = None) -> SimRun:
    """Fly from the mission's start until the commander has nothing more to say or the vehicle is stopped.

    At a surfacing the commander gets the fix (after the surface time, drifting in the truth); at a yo's top
    underwater it gets where it expected the vehicle (dead reckoning: there is no fix underwater). A run arrives
    when it ends within `arrival_m` of the goal (default: one cell of the truth's grid).
    """
    plan = mission.waypoints
    glide = mission.glide
    arrival = truth.cell if arrival_m is None else arrival_m
    gx, gy = float(plan.x_m[-1]), float(plan.y_m[-1])
    x, y, t = float(plan.x_m[0]), float(plan.y_m[0]), 0.0
    pieces: list[np.ndarray] = [np.array([[t, x, y, 0.0]])]
    surfacings: list[Surfacing] = []
    events: list[SimEvent] = []
    planned_index = 0
    planned_xy = (x, y)
    outcome = "completed"
    max_cycle = 50.0 * max(mission.travel_time_s, 3600.0) / max(len(plan) - 1, 1) + 3600.0
    k = 0
    up, reckoned = True, (x, y)
    while True:
        error = math.hypot(x - planned_xy[0], y - planned_xy[1])
        command = commander.issue(k, *((x, y) if up else reckoned), t)
        notes = (command.note,) if command is not None and command.note else ()
        surfacings.append(Surfacing(k, t, x, y, planned_index, planned_xy, error, command, notes, up))
        if progress is not None:
            progress(k, t)
        if command is None:
            if commander.stopped_because:
                events.append(SimEvent(t, "stopped", commander.stopped_because, x, y))
            break
        samples, code = glide_through(truth, truth.depth, x, y, t, math.radians(command.heading_deg),
                                      command.dive_depth_m, ratio=glide.glide_ratio, vg=glide.speed_mps,
                                      water=glide.water_frame, dt=dt, max_time=max_cycle,
                                      altitude=glide.bottom_clearance_m,
                                      tops=(0.0 if up else glide.climb_depth_m,
                                            0.0 if command.surfaces else glide.climb_depth_m))
        pieces.append(samples[1:])
        t, x, y = float(samples[-1, 0]), float(samples[-1, 1]), float(samples[-1, 2])
        planned_index = command.target
        planned_xy = command.expect_xy or command.target_xy or (float(plan.x_m[planned_index]),
                                                                float(plan.y_m[planned_index]))
        up, reckoned = command.surfaces, planned_xy
        k += 1
        if code == SURFACED and up and command.surface_s > 0:  # the fix and the call, drifting
            drift = drift_at_surface(truth, x, y, t, command.surface_s)
            pieces.append(drift[1:])
            t, x, y = float(drift[-1, 0]), float(drift[-1, 1]), float(drift[-1, 2])
        if code != SURFACED:
            outcome = OUTCOMES[code]
            events.append(SimEvent(t, outcome, f"{outcome.replace('_', ' ')} during cycle {k - 1} at depth "
                                               f"{samples[-1, 3]:.1f} m", x, y, float(samples[-1, 3])))
            surfacings.append(Surfacing(k, t, x, y, planned_index, planned_xy,
                                        math.hypot(x - planned_xy[0], y - planned_xy[1]), None,
                                        (outcome,)))
            break
    track = np.concatenate(pieces)
    final_error = math.hypot(x - gx, y - gy)
    return SimRun(surfacings=surfacings, trace=Trace(track[:, 0], track[:, 1], track[:, 2], track[:, 3]),
                  arrived=outcome == "completed" and final_error <= arrival, final_error_m=final_error,
                  duration_s=t, outcome=outcome, events=tuple(events))
