"""Travel planning (paper 2.2.2 and 3.2): glide cycles per leg, surfacing waypoints and commands."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import OptionError, PlanningError
from ..ocean.gridmap import GridMap
from ..plan.cellpath import CellPath, step_times
from ..plan.velocity import course_deg, through_water_heading
from .legs import Legs, cut_legs

SAMPLES_PER_HALF_CYCLE = 8


@dataclass(frozen=True)
class GlideSettings:
    """The vehicle's glide limits: λ, clearance over the seabed, h/f, and the shallowest useful dive."""

    speed_mps: float = 0.3
    max_depth_m: float = 1000.0
    bottom_clearance_m: float = 10.0
    glide_ratio: float = 0.2
    min_dive_depth_m: float = 10.0

    def check(self) -> None:
        for name in ("max_depth_m", "glide_ratio", "min_dive_depth_m"):
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise OptionError(f"--{name[:-2].replace('_', '-')} must be a positive number; got {value}")
        if not self.bottom_clearance_m >= 0:
            raise OptionError(f"--bottom-clearance must be zero or more metres; got {self.bottom_clearance_m}")
        if self.min_dive_depth_m > self.max_depth_m:
            raise OptionError("--min-dive-depth is deeper than --max-depth")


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


def _geographic(grid: GridMap, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
    if grid.crs is None:
        return None, None
    from ..ocean.geo import Projection

    return Projection(grid.crs).latlon(x, y)


def _leg_limit(grid: GridMap, legs: Legs, cells: np.ndarray, glide: GlideSettings) -> np.ndarray:
    """ε = min(λ, μ − clearance) per leg; a leg too shallow to glide is refused by name and place."""
    limit = np.minimum(glide.max_depth_m, legs.shallowest_m - glide.bottom_clearance_m)
    bad = np.flatnonzero(limit < glide.min_dive_depth_m)
    if bad.size:
        i = int(bad[0])
        a, b = legs.bounds[i]
        where = f"cells {cells[a][0]},{cells[a][1]} to {cells[b][0]},{cells[b][1]}"
        latlon = grid.cell_latlon((int(cells[a][0]), int(cells[a][1])))
        if latlon:
            where += f" (from {latlon[0]:.4f},{latlon[1]:.4f})"
        raise PlanningError(
            f"leg {i} ({where}) passes over {legs.shallowest_m[i]:.1f} m of water: with "
            f"{glide.bottom_clearance_m:g} m clearance that leaves less than the {glide.min_dive_depth_m:g} m "
            "needed to glide; lower --bottom-clearance or plan around the shallows"
        )
    return limit


def plan_mission(grid: GridMap, path: CellPath, glide: GlideSettings) -> Mission:
    """Split a feasible path into glide cycles and give each surfacing its command and ETA."""
    glide.check()
    if not path.feasible:
        raise PlanningError("the path cannot be travelled, so it has no waypoints; plan with astar or neural")
    cells = np.asarray(path.cells, dtype=np.int64)
    legs = cut_legs(grid, cells, path.neighbours)
    limit = _leg_limit(grid, legs, cells, glide)
    px = grid.x[cells[:, 0]]
    py = grid.y[cells[:, 1]]
    times = step_times(grid, cells, glide.speed_mps, path.neighbours, path.depart_s)
    eta_at_cell = np.concatenate([[0.0], np.cumsum(times)])
    step_len = np.hypot(np.diff(px), np.diff(py))
    along_at_cell = np.concatenate([[0.0], np.cumsum(step_len)])

    rows: list[tuple[float, float, int, str]] = []  # along-track distance, dive depth, leg, kind
    for i, (a, b) in enumerate(legs.bounds):
        length = along_at_cell[b] - along_at_cell[a]
        n = max(1, math.ceil(length / (limit[i] / glide.glide_ratio) - 1e-9))
        f = length / n
        for k in range(n):
            kind = "start" if i == 0 and k == 0 else ("turn" if k == 0 else "surfacing")
            rows.append((along_at_cell[a] + k * f, min(glide.glide_ratio * f, limit[i]), i, kind))
    rows.append((along_at_cell[-1], 0.0, max(len(legs.bounds) - 1, 0), "goal"))
    along = np.array([r[0] for r in rows])

    def locate(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Position, time and step index at along-track distances s."""
        step = np.clip(np.searchsorted(along_at_cell, s, side="right") - 1, 0, max(len(step_len) - 1, 0))
        if len(step_len) == 0:
            return px[:1].repeat(len(s)), py[:1].repeat(len(s)), np.zeros(len(s)), step
        frac = np.clip((s - along_at_cell[step]) / step_len[step], 0.0, 1.0)
        x = px[step] + frac * (px[step + 1] - px[step])
        y = py[step] + frac * (py[step + 1] - py[step])
        t = eta_at_cell[step] + frac * times[step]
        return x, y, t, step

    wx, wy, eta, step = locate(along)
    heading = np.zeros(len(along))
    course = np.zeros(len(along))
    for j in range(len(along) - 1):  # one entry per glide cycle
        k = int(step[j])
        ex, ey = px[k + 1] - px[k], py[k + 1] - py[k]
        norm = math.hypot(ex, ey)
        cx, cy = (int(c) for c in cells[k])
        cu, cv = (grid.series.value(cx, cy, path.depart_s + eta[j]) if grid.series is not None
                  else (grid.u[cy, cx], grid.v[cy, cx]))  # the current of the cycle's time
        heading[j] = through_water_heading(cu, cv, ex / norm, ey / norm, glide.speed_mps)
        course[j] = course_deg(ex / norm, ey / norm)
    if len(along) > 1:
        heading[-1] = heading[-2]
        course[-1] = course[-2]
    eta[-1] = eta_at_cell[-1]
    lat, lon = _geographic(grid, wx, wy)
    dive = np.array([r[1] for r in rows])
    waypoints = Waypoints(x_m=wx, y_m=wy, lat=lat, lon=lon, dive_depth_m=dive, heading_deg=heading,
                          course_deg=course, eta_s=eta, leg=np.array([r[2] for r in rows], dtype=np.int64),
                          kind=tuple(r[3] for r in rows))
    ax, ay, at, _ = locate((along[:-1] + along[1:]) / 2.0)
    alat, alon = _geographic(grid, ax, ay)
    apexes = Apexes(x_m=ax, y_m=ay, lat=alat, lon=alon, t_s=at)
    trajectory = _sawtooth(grid, along, dive, locate)
    return Mission(waypoints=waypoints, apexes=apexes, trajectory=trajectory, legs=legs, leg_limit_m=limit, glide=glide,
                   travel_time_s=float(eta_at_cell[-1]), crs=grid.crs)


def _sawtooth(grid: GridMap, along: np.ndarray, dive: np.ndarray, locate) -> Trajectory:
    """Each cycle a V: surface, down to its dive depth at the horizontal midpoint, back up."""
    m = SAMPLES_PER_HALF_CYCLE
    shape = np.linspace(0.0, 1.0, 2 * m + 1)
    starts = along[:-1]
    lengths = np.diff(along)
    s = np.concatenate([(starts[:, None] + lengths[:, None] * shape[None, :-1]).ravel(), along[-1:]])
    z = np.concatenate([(dive[:-1, None] * (1.0 - np.abs(2.0 * shape[None, :-1] - 1.0))).ravel(), [0.0]])
    x, y, t, _ = locate(s)
    lat, lon = _geographic(grid, x, y)
    return Trajectory(t_s=t, x_m=x, y_m=y, z_m=z, lat=lat, lon=lon)
