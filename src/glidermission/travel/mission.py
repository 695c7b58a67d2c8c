"""Travel planning (paper 2.2.2 and 3.2, made to fly): glide cycles, surfacing waypoints and their commands.

The path is cut at its turns; each stretch between turns gets as few cycles as the seabed under it allows
(equal where they can be, so only the cycles over a shoal are shallow); each cycle's heading and dive are
solved by shooting in the continuous field (steer.py), so that held open loop they bring the vehicle up at
the next surfacing waypoint, which lies on the planned route; every flown V is checked against the seabed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import OptionError, PlanningError
from ..ocean.gridmap import GridMap
from ..plan.cellpath import CellPath, step_times
from .legs import Legs, cut_legs, inflection_indices, touched_cells

SAMPLES_PER_HALF_CYCLE = 8
MAX_CYCLES = 20_000  # a year of 30-minute cycles; more is a typing error (and gigabytes of plan.json)


GLIDE_FRAMES = ("water", "ground")
# (field, option, lowest, highest, unit, why): values outside are typing errors, not vehicles
PLAUSIBLE = (
    ("speed_mps", "--speed", 0.01, 5.0, "m/s", "gliders fly 0.2-0.5 m/s, hybrid AUVs up to about 2"),
    ("glide_ratio", "--glide-ratio", 0.01, 2.0, "", "h/f of a glide is about tan(pitch)/2: 0.1-0.6 at 10-50°"),
    ("max_depth_m", "--max-depth", 1.0, 11_000.0, "m", "the deepest ocean is about 11,000 m"),
    ("bottom_clearance_m", "--bottom-clearance", 0.0, 1_000.0, "m", "metres of water kept under the dive"),
)


@dataclass(frozen=True)
class GlideSettings:
    """The vehicle's glide: speed, λ, clearance over the seabed, h/f, the shallowest useful dive, and whether h/f
    holds through the water (fixed pitch, what a glider does) or over the ground (the paper's rule)."""

    speed_mps: float = 0.3
    max_depth_m: float = 1000.0
    bottom_clearance_m: float = 10.0
    glide_ratio: float = 0.2
    min_dive_depth_m: float = 10.0
    glide_frame: str = "water"

    @property
    def water_frame(self) -> bool:
        return self.glide_frame == "water"

    @property
    def min_water_m(self) -> float:
        """The shallowest water one V fits in: bottom clearance + minimum dive (glidable water)."""
        return self.bottom_clearance_m + self.min_dive_depth_m

    def check(self) -> None:
        for name, flag in (("max_depth_m", "--max-depth"), ("glide_ratio", "--glide-ratio"),
                           ("min_dive_depth_m", "--min-dive-depth")):
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise OptionError(f"{flag} must be a positive number; got {value}")
        if not self.bottom_clearance_m >= 0:
            raise OptionError(f"--bottom-clearance must be zero or more metres; got {self.bottom_clearance_m}")
        if self.min_dive_depth_m > self.max_depth_m:
            raise OptionError("--min-dive-depth is deeper than --max-depth")
        if self.glide_frame not in GLIDE_FRAMES:
            raise OptionError(f"--glide-frame must be water or ground; got '{self.glide_frame}'")
        if not (self.speed_mps > 0 and math.isfinite(self.speed_mps)):
            raise OptionError(f"--speed must be a positive number of m/s; got {self.speed_mps}")
        for value, flag, low, high, unit, why in PLAUSIBLE:
            given = getattr(self, value)
            if not low <= given <= high:
                raise OptionError(f"{flag} {given:g} is not plausible: give {low:g}..{high:g} {unit} ({why})")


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
    kind: tuple[str, ...]
    open_loop_miss_m: np.ndarray | None = None  # where the cycle's command, flown open loop, surfaces from the next

    def __len__(self) -> int:
        return len(self.x_m)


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
        return len(self.waypoints) - 1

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


def _step_limits(grid: GridMap, cells: np.ndarray, neighbours: int, glide: GlideSettings) -> np.ndarray:
    """ε of each step of the path: min(λ, shallowest water the step passes over or touches − clearance)."""
    limits = np.empty(len(cells) - 1)
    for k in range(len(cells) - 1):
        touched = touched_cells(cells[k:k + 2], neighbours)
        limits[k] = min(glide.max_depth_m, grid.depth[touched[:, 1], touched[:, 0]].min() - glide.bottom_clearance_m)
    return limits


def _too_shallow(grid: GridMap, cells: np.ndarray, legs: Legs, step: int, glide: GlideSettings) -> PlanningError:
    leg = int(np.searchsorted(legs.bounds[:, 1], step, side="right"))
    leg = min(leg, len(legs.bounds) - 1)
    a, b = legs.bounds[leg]
    where = f"cells {cells[a][0]},{cells[a][1]} to {cells[b][0]},{cells[b][1]}"
    latlon = grid.cell_latlon((int(cells[step][0]), int(cells[step][1])))
    if latlon:
        where += f" (at {latlon[0]:.4f},{latlon[1]:.4f})"
    return PlanningError(
        f"leg {leg} ({where}) passes over {legs.shallowest_m[leg]:.1f} m of water: with "
        f"{glide.bottom_clearance_m:g} m clearance that leaves less than the {glide.min_dive_depth_m:g} m "
        "needed to glide; lower --bottom-clearance or plan around the shallows"
    )


class _Route:
    """The planned route as a polyline of cell centres, measured by the route clock (water frame: the planner's
    times) or by distance over the ground (ground frame)."""

    def __init__(self, grid: GridMap, cells: np.ndarray, times: np.ndarray, water: bool):
        self.x = grid.x[cells[:, 0]]
        self.y = grid.y[cells[:, 1]]
        steps = times if water else np.hypot(np.diff(self.x), np.diff(self.y))
        self.at = np.concatenate([[0.0], np.cumsum(steps)])

    def point(self, u: float) -> tuple[float, float]:
        return float(np.interp(u, self.at, self.x)), float(np.interp(u, self.at, self.y))

    def step(self, u: float) -> int:
        return int(np.clip(np.searchsorted(self.at, u, side="right") - 1, 0, len(self.at) - 2))

    def limit(self, limits: np.ndarray, a: float, b: float) -> float:
        """The tightest ε of the steps the stretch [a, b] runs along."""
        i, j = self.step(a), self.step(max(a, b - 1e-9 * max(1.0, b)))
        return float(limits[i:j + 1].min())


def _stops(route: _Route, turns: np.ndarray, need: float) -> list[float]:
    """Where the vehicle must surface: at every turn, except where the stretch from the last stop is too short for
    one cycle of the minimum dive depth (the cycle then spans the turn)."""
    stops = [0.0]
    end = route.at[-1]
    for i in turns[1:-1]:
        u = route.at[i]
        if u - stops[-1] >= need and end - u >= need:
            stops.append(float(u))
    stops.append(float(end))
    return stops


def _longest(route: _Route, limits: np.ndarray, u: float, b: float, per_metre: float) -> float:
    """The farthest end (≤ b) of a cycle from u whose dive fits the tightest ε of every step it runs along."""
    tightest = np.inf
    k = route.step(u)
    while True:
        start = max(route.at[k], u)
        with_k = min(tightest, limits[k])
        reach = u + with_k / per_metre
        if reach <= start + 1e-9 * max(1.0, start):  # this step's seabed stops the cycle before it
            return min(start, u + tightest / per_metre) if np.isfinite(tightest) else reach
        tightest = with_k
        end = min(route.at[k + 1], b)
        if reach < end or end >= b - 1e-9 * max(1.0, b):
            return min(reach, b)
        k += 1


def _cycles(route: _Route, limits: np.ndarray, a: float, b: float, per_metre: float) -> list[float]:
    """Cycle boundaries along the stretch [a, b]: as few cycles as the seabed allows, equal where they can be.

    `per_metre` turns a stretch of the route measure into a dive depth (γ·Vg in the water frame, γ on the
    ground)."""
    greedy = [a]
    u = a
    while u < b - 1e-9 * max(1.0, b):
        greedy.append(_longest(route, limits, u, b, per_metre))
        u = greedy[-1]
    n = len(greedy) - 1

    def fits(marks: list[float]) -> bool:
        return all((q - p) * per_metre <= route.limit(limits, p, q) + 1e-9 for p, q in zip(marks[:-1], marks[1:]))

    for k in range(n, 1, -1):  # the greedy leaves a short last cycle: share the end among as many as fit
        tail = list(np.linspace(greedy[n - k], b, k + 1))
        if fits(tail):
            return greedy[:n - k] + tail
    return greedy


def plan_mission(grid: GridMap, path: CellPath, glide: GlideSettings) -> Mission:
    """Cut a feasible path into glide cycles that fly: each surfacing's heading and dive solved so that, held open
    loop in the continuous field, they bring the vehicle up at the next surfacing; dives follow the seabed."""
    from ..ocean.flow import FlowField
    from .steer import seabed_margin, solve_cycle

    glide.check()
    if not path.feasible:
        raise PlanningError("the path cannot be travelled, so it has no waypoints; plan with astar or neural")
    cells = np.asarray(path.cells, dtype=np.int64)
    if len(cells) < 2:
        raise PlanningError("the start and the goal are the same cell: there is nothing to glide; choose a goal "
                            "at least one glide cycle away")
    legs = cut_legs(grid, cells, path.neighbours)
    limits = _step_limits(grid, cells, path.neighbours, glide)
    shallow = np.flatnonzero(limits < glide.min_dive_depth_m)
    if shallow.size:
        raise _too_shallow(grid, cells, legs, int(shallow[0]), glide)
    water, vg, ratio = glide.water_frame, glide.speed_mps, glide.glide_ratio
    times = step_times(grid, cells, vg, path.neighbours, path.depart_s)
    route = _Route(grid, cells, times, water)
    per_metre = ratio * (vg if water else 1.0)
    need = glide.min_dive_depth_m / per_metre
    if route.at[-1] < need * (1 - 1e-9):
        raise PlanningError(f"the route is shorter than one glide cycle of the {glide.min_dive_depth_m:g} m minimum "
                            "dive depth; choose a goal farther away or lower --min-dive-depth")
    turns = inflection_indices(cells)
    stops = _stops(route, turns, need)
    marks: list[float] = []
    for a, b in zip(stops[:-1], stops[1:]):
        marks += _cycles(route, limits, a, b, per_metre)[:-1]
    marks.append(stops[-1])
    if len(marks) - 1 > MAX_CYCLES:
        raise OptionError(f"the route needs {len(marks) - 1:,} glide cycles, more than the {MAX_CYCLES:,} a mission "
                          "may hold; dive deeper (--max-depth, --min-dive-depth), lower --glide-ratio, or choose a "
                          "nearer goal")
    flow = FlowField.from_grid(grid, path.depart_s)
    seabed = np.where(grid.water, 1e9, -1.0)  # the solve flies free; the V is checked against the seabed after

    solved = []
    t = 0.0
    queue = [(p, q, 0) for p, q in zip(marks[:-1], marks[1:])]
    while queue:
        p, q, splits = queue.pop(0)
        (x0, y0), (x1, y1) = route.point(p), route.point(q)
        cycle = solve_cycle(flow, seabed, x0, y0, t, x1, y1, vg, ratio, water)
        limit = route.limit(limits, p, q)
        fits = (cycle.outcome == 0 and cycle.dive_m <= min(limit, glide.max_depth_m) + 1e-6
                and seabed_margin(flow, cycle.track, glide.bottom_clearance_m) >= -1e-6)
        if not fits:
            if splits >= MAX_SPLITS or (q - p) / 2 < need:
                where = grid.cell_latlon(tuple(int(c) for c in cells[route.step(p)]))
                raise PlanningError(
                    f"no glide cycle from {x0:.0f},{y0:.0f} m" + (f" ({where[0]:.4f},{where[1]:.4f})" if where else "")
                    + " clears the seabed and stays in water in these currents; lower --bottom-clearance, raise "
                    "--speed, or plan with more moves (--neighbours 16)")
            mid = (p + q) / 2
            queue[:0] = [(p, mid, splits + 1), (mid, q, splits + 1)]
            continue
        solved.append((p, q, cycle, t))
        t += cycle.duration_s
    return _assemble(grid, cells, legs, limits, route, turns, solved, glide, t)


def _assemble(grid, cells, legs, limits, route, turns, solved, glide, total) -> Mission:
    n = len(solved)
    turn_marks = {float(route.at[i]) for i in turns[1:-1]}
    wx = np.array([route.point(p)[0] for p, _, _, _ in solved] + [route.x[-1]])
    wy = np.array([route.point(p)[1] for p, _, _, _ in solved] + [route.y[-1]])
    heading = np.array([c.heading_deg for _, _, c, _ in solved] + [solved[-1][2].heading_deg])
    course = np.array([float(np.degrees(np.arctan2(wx[k + 1] - wx[k], wy[k + 1] - wy[k])) % 360.0)
                       for k in range(n)] + [0.0])
    course[-1] = course[-2]
    eta = np.array([t for _, _, _, t in solved] + [total])
    dive = np.array([c.dive_m for _, _, c, _ in solved] + [0.0])
    miss = np.array([c.miss_m for _, _, c, _ in solved] + [0.0])
    steps = [route.step(p) for p, _, _, _ in solved] + [len(cells) - 2]
    leg = np.searchsorted(legs.bounds[:, 1], steps, side="right").clip(0, len(legs.bounds) - 1).astype(np.int64)
    kind = tuple(["start"] + ["turn" if p in turn_marks else "surfacing" for p, _, _, _ in solved[1:]] + ["goal"])
    lat, lon = _geographic(grid, wx, wy)
    waypoints = Waypoints(x_m=wx, y_m=wy, lat=lat, lon=lon, dive_depth_m=dive, heading_deg=heading,
                          course_deg=course, eta_s=eta, leg=leg, kind=kind, open_loop_miss_m=miss)
    deepest = [c.track[int(np.argmax(c.track[:, 3]))] for _, _, c, _ in solved]
    ax = np.array([d[1] for d in deepest])
    ay = np.array([d[2] for d in deepest])
    alat, alon = _geographic(grid, ax, ay)
    apexes = Apexes(x_m=ax, y_m=ay, lat=alat, lon=alon, t_s=np.array([d[0] for d in deepest]))
    trajectory = _sawtooth(grid, [c.track for _, _, c, _ in solved])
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
