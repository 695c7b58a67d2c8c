"""Travel planning (paper 2.2.2 and 3.2, made to fly): glide cycles, surfacing waypoints and their commands.

The path is cut at its turns; each stretch between turns gets as few cycles as the seabed under it allows
(equal where they can be, so only the cycles over a shoal are shallow); each cycle's heading and dive are
solved by shooting in the continuous field (steer.py), so that held open loop they bring the vehicle up at
the next surfacing waypoint, which lies on the planned route; every flown V is checked against the seabed.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..errors import OptionError, PlanningError
from ..ocean.gridmap import GridMap
from ..plan.cellpath import CellPath, route_line
from .cycles import Route, cycle_marks, surfacing_stops
from .legs import Legs, cut_legs, densified, segment_depths
from .settings import GlideSettings

if TYPE_CHECKING:
    from .steer import Cycle

SAMPLES_PER_HALF_CYCLE = 8
MAX_CYCLES = 20_000  # a year of 30-minute cycles; more is a typing error (and gigabytes of plan.json)


@dataclass(frozen=True)
class Waypoints:
    """Surfacing points, start first and goal last; the dive and heading are those of the cycle that starts here."""

    x_m: np.ndarray
    y_m: np.ndarray
    lat: np.ndarray | None
    lon: np.ndarray | None
    dive_depth_m: np.ndarray
    heading_deg: np.ndarray
    course_deg: np.ndarray
    eta_s: np.ndarray
    leg: np.ndarray
    kind: tuple[str, ...]  # start, surfacing, turn (a surfacing at a turn), via, yo, underwater_turn, goal
    open_loop_miss_m: np.ndarray | None = None  # where the cycle's command, flown open loop, surfaces from the next
    surface_s: np.ndarray | None = None  # time at the surface on arrival (the fix and the call); None: none

    def __len__(self) -> int:
        return len(self.x_m)

    @cached_property
    def surfaced(self) -> np.ndarray:
        """Whether the vehicle is at the surface at each waypoint (a yo's top is underwater, without a fix); read
        per cycle by the commanders, so made once."""
        return np.array([k not in UNDERWATER for k in self.kind], dtype=bool)

    @property
    def dwell_s(self) -> np.ndarray:
        """Seconds at the surface at each waypoint (0 where none is spent)."""
        return np.zeros(len(self)) if self.surface_s is None else self.surface_s


UNDERWATER = ("yo", "underwater_turn")  # waypoint kinds where a cycle ends below the surface


@dataclass(frozen=True)
class Trajectory:
    """The 3-D sawtooth, sampled: z positive down."""

    t_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    z_m: np.ndarray
    lat: np.ndarray | None
    lon: np.ndarray | None


@dataclass(frozen=True)
class Apexes:
    """The deepest point of each glide cycle: at the cycle's horizontal midpoint."""

    x_m: np.ndarray
    y_m: np.ndarray
    lat: np.ndarray | None
    lon: np.ndarray | None
    t_s: np.ndarray


@dataclass(frozen=True)
class Mission:
    """A planned mission: surfacing waypoints with their commands, deepest points, legs and the flown sawtooth."""
    waypoints: Waypoints
    apexes: Apexes
    trajectory: Trajectory
    legs: Legs
    leg_limit_m: np.ndarray  # ε per leg
    glide: GlideSettings
    travel_time_s: float
    crs: str | None

    @property
    def cycle_count(self) -> int:
        """Glide cycles (V-cycles and yos)."""
        return len(self.waypoints) - 1

    @property
    def surfacings(self) -> int:
        """Surfacings on the way, the start and the goal apart: where the surface time is spent."""
        return int(self.waypoints.surfaced[1:-1].sum())

    @property
    def yos(self) -> int:
        """Cycles that end underwater, at a yo's top."""
        return int((~self.waypoints.surfaced[1:]).sum())

    @property
    def surface_time_s(self) -> float:
        """Time spent at the surface on the way, part of the travel time."""
        return float(self.waypoints.dwell_s.sum())

    @property
    def dive_range_m(self) -> tuple[float, float]:
        """The shallowest and the deepest dive of the mission's cycles (0, 0 without cycles)."""
        dives = self.waypoints.dive_depth_m[:-1]
        return (float(dives.min()), float(dives.max())) if dives.size else (0.0, 0.0)


def _geographic(grid: GridMap, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
    if grid.crs is None:
        return None, None
    from ..ocean.geo import Projection

    return Projection(grid.crs).latlon(x, y)


MAX_SPLITS = 6  # halvings of a cycle whose flown V would not clear the seabed


def _too_shallow(grid: GridMap, route: Route, legs: Legs, step: int, glide: GlideSettings) -> PlanningError:
    leg = int(np.searchsorted(legs.bounds[:, 1], step, side="right"))
    leg = min(leg, len(legs.bounds) - 1)
    a, b = (grid.cell_at(route.x[k], route.y[k]) for k in legs.bounds[leg])
    where = f"cells {a[0]},{a[1]} to {b[0]},{b[1]}"
    latlon = grid.cell_latlon(grid.cell_at(route.x[step], route.y[step]))
    if latlon:
        where += f" (at {latlon[0]:.4f},{latlon[1]:.4f})"
    return PlanningError(
        f"leg {leg} ({where}) passes over {legs.shallowest_m[leg]:.1f} m of water: with "
        f"{glide.bottom_clearance_m:g} m clearance that leaves less than the {glide.min_dive_depth_m:g} m "
        "needed to glide; lower --bottom-clearance or plan around the shallows"
    )


def plan_mission(grid: GridMap, path: CellPath, glide: GlideSettings) -> Mission:
    """Cut a feasible path into glide cycles that fly: each surfacing's heading and dive solved so that, held open
    loop in the continuous field, they bring the vehicle up at the next surfacing; dives follow the seabed."""
    from ..ocean.flow import FlowField
    from .glide import drift_at_surface
    from .steer import seabed_margin, solve_cycle

    glide.check()
    if not path.feasible:
        raise PlanningError("the path cannot be travelled, so it has no waypoints; plan with astar or neural")
    if len(path.cells) < 2:
        raise PlanningError("the start and the goal are the same cell: there is nothing to glide; choose a goal "
                            "at least one glide cycle away")
    water, vg, ratio = glide.water_frame, glide.speed_mps, glide.glide_ratio
    line = route_line(grid, path, vg)
    if path.line is not None:
        line = densified(line, grid.cell_size_m)
    depths = segment_depths(grid, line)
    legs = cut_legs(line, depths)  # ε of each segment: min(λ, shallowest water it passes over − clearance)
    limits = np.minimum(glide.max_depth_m, depths - glide.bottom_clearance_m)
    route = Route(line, water)
    shallow = np.flatnonzero(limits < glide.min_dive_depth_m)
    if shallow.size:
        raise _too_shallow(grid, route, legs, int(shallow[0]), glide)
    per_metre = ratio * (vg if water else 1.0)
    top = glide.yo_top_m  # the excursion of a yo is its dive below the climb depth
    need = (glide.min_dive_depth_m - top) / per_metre
    if route.at[-1] < need * (1 - 1e-9):
        raise PlanningError(f"the route is shorter than one glide cycle of the {glide.min_dive_depth_m:g} m minimum "
                            "dive depth; choose a goal farther away or lower --min-dive-depth")
    turns = line.turns
    stops = surfacing_stops(route, turns, need, line.vias)
    via_marks = {float(route.at[i]) for i in line.vias}
    marks: list[float] = []
    for a, b in zip(stops[:-1], stops[1:]):
        marks += cycle_marks(route, limits - top, a, b, per_metre)[:-1]
    marks.append(stops[-1])
    if len(marks) - 1 > MAX_CYCLES:
        raise OptionError(f"the route needs {len(marks) - 1:,} glide cycles, more than the {MAX_CYCLES:,} a mission "
                          "may hold; dive deeper (--max-depth, --min-dive-depth), lower --glide-ratio, or choose a "
                          "nearer goal")
    flow = FlowField.from_grid(grid, path.depart_s)
    seabed = np.where(grid.water, 1e9, -1.0)  # the solve flies free; the V is checked against the seabed after

    solved = []
    t, left = 0.0, 0.0  # the clock, and when the vehicle last left the surface
    here, up = route.point(marks[0]), True  # where the next cycle starts, and whether at the surface
    queue = [(p, q, 0) for p, q in zip(marks[:-1], marks[1:])]
    while queue:
        p, q, splits = queue.pop(0)
        (x0, y0), (x1, y1) = here, route.point(q)
        tops = (0.0 if up else top, 0.0 if q == marks[-1] or q in via_marks else top)
        cycle = solve_cycle(flow, seabed, x0, y0, t, x1, y1, vg, ratio, water, tops=tops)
        if tops[1] > 0 and t + cycle.duration_s - left >= glide.surface_interval:  # time to surface
            tops = (tops[0], 0.0)
            cycle = solve_cycle(flow, seabed, x0, y0, t, x1, y1, vg, ratio, water, tops=tops)
        limit = route.limit(limits, p, q)
        fits = (cycle.outcome == 0 and cycle.dive_m <= min(limit, glide.max_depth_m) + 1e-6
                and seabed_margin(flow, cycle.track, glide.bottom_clearance_m) >= -1e-6
                and not grid.touches_nogo(cycle.track[:, 1], cycle.track[:, 2]))
        if not fits:
            if splits >= MAX_SPLITS or (q - p) / 2 < need:
                where = grid.cell_latlon(grid.cell_at(x0, y0))
                raise PlanningError(
                    f"no glide cycle from {x0:.0f},{y0:.0f} m" + (f" ({where[0]:.4f},{where[1]:.4f})" if where else "")
                    + " clears the seabed and stays in water in these currents; lower --bottom-clearance, raise "
                    "--speed, or plan with more moves (--neighbours 16)")
            mid = (p + q) / 2
            queue[:0] = [(p, mid, splits + 1), (mid, q, splits + 1)]
            continue
        t += cycle.duration_s
        up = tops[1] == 0.0
        drift = drift_at_surface(flow, x1, y1, t, glide.surface_time if up and q != marks[-1] else 0.0)
        solved.append(Solved(p, cycle, t - cycle.duration_s, tops, drift))
        t, here = float(drift[-1, 0]), (float(drift[-1, 1]), float(drift[-1, 2]))
        left = t if up else left
    return _assemble(grid, legs, limits, route, turns, solved, glide, t, via_marks)


class Solved(NamedTuple):
    """One cycle of the mission as solved: where it starts on the route clock, the cycle, when it starts, the
    depths it starts and ends at (0: the surface) and its drift at the surface after it (one sample: none)."""

    at: float
    cycle: Cycle
    start_s: float
    tops: tuple[float, float]
    drift: np.ndarray


def _assemble(grid, legs, limits, route, turns, solved, glide, total, via_marks) -> Mission:
    n = len(solved)
    turn_marks = {float(route.at[i]) for i in turns[1:-1]}
    wx = np.array([route.point(s.at)[0] for s in solved] + [route.x[-1]])
    wy = np.array([route.point(s.at)[1] for s in solved] + [route.y[-1]])
    heading = np.array([s.cycle.heading_deg for s in solved] + [solved[-1].cycle.heading_deg])
    course = np.array([float(np.degrees(np.arctan2(wx[k + 1] - wx[k], wy[k + 1] - wy[k])) % 360.0)
                       for k in range(n)] + [0.0])
    course[-1] = course[-2]
    eta = np.array([0.0] + [s.start_s + s.cycle.duration_s for s in solved])
    dwell = np.array([0.0] + [float(s.drift[-1, 0] - s.drift[0, 0]) for s in solved])
    dive = np.array([s.cycle.dive_m for s in solved] + [0.0])
    miss = np.array([s.cycle.miss_m for s in solved] + [0.0])
    steps = [route.step(s.at) for s in solved] + [len(route.x) - 2]
    leg = np.searchsorted(legs.bounds[:, 1], steps, side="right").clip(0, len(legs.bounds) - 1).astype(np.int64)
    kinds = []
    for s in solved[1:]:
        turn, surfaced = s.at in turn_marks, s.tops[0] == 0.0
        if s.at in via_marks:
            kinds.append("via")
            continue
        kinds.append(("turn" if turn else "surfacing") if surfaced else ("underwater_turn" if turn else "yo"))
    kind = tuple(["start"] + kinds + ["goal"])
    lat, lon = _geographic(grid, wx, wy)
    waypoints = Waypoints(x_m=wx, y_m=wy, lat=lat, lon=lon, dive_depth_m=dive, heading_deg=heading,
                          course_deg=course, eta_s=eta, leg=leg, kind=kind, open_loop_miss_m=miss,
                          surface_s=dwell if dwell.any() else None)
    deepest = [s.cycle.track[int(np.argmax(s.cycle.track[:, 3]))] for s in solved]
    ax = np.array([d[1] for d in deepest])
    ay = np.array([d[2] for d in deepest])
    alat, alon = _geographic(grid, ax, ay)
    apexes = Apexes(x_m=ax, y_m=ay, lat=alat, lon=alon, t_s=np.array([d[0] for d in deepest]))
    trajectory = _sawtooth(grid, [piece for s in solved for piece in (s.cycle.track, s.drift) if len(piece) > 1])
    leg_limit = np.array([limits[a:max(b, a + 1)].min() for a, b in legs.bounds])
    return Mission(waypoints=waypoints, apexes=apexes, trajectory=trajectory, legs=legs, leg_limit_m=leg_limit,
                   glide=glide, travel_time_s=float(total), crs=grid.crs)


def _sawtooth(grid: GridMap, tracks: list[np.ndarray]) -> Trajectory:
    """Each cycle's flown V, resampled evenly in time: surface, down to its dive depth, back up."""
    m = SAMPLES_PER_HALF_CYCLE
    pieces = []
    for track in tracks:
        at = np.linspace(track[0, 0], track[-1, 0], 2 * m + 1)[:-1]
        pieces.append(np.stack([at, *(np.interp(at, track[:, 0], track[:, k]) for k in (1, 2, 3))], axis=1))
    last = tracks[-1][-1:]
    samples = np.concatenate(pieces + [last])
    samples[-1, 3] = 0.0
    lat, lon = _geographic(grid, samples[:, 1], samples[:, 2])
    return Trajectory(t_s=samples[:, 0], x_m=samples[:, 1], y_m=samples[:, 2], z_m=samples[:, 3], lat=lat, lon=lon)
