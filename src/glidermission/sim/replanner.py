"""The pilot who re-plans at the surface: from the fix to the goal, with the newest forecast issued by then, with
the plan's own planner and glide settings, then flies the new mission closed loop until the next re-plan.

At each surfacing (or once `every` seconds have passed) it re-plans when a newer forecast has been issued;
with the forecast in use it keeps its route and steers closed loop (re-planning with the same forecast from a
fix off the route would only lead back to a route the truth has already proved wrong)."""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime, timedelta

import numpy as np

from ..errors import PlanningError
from ..ocean.flow import FlowField
from ..ocean.gridmap import GridMap
from ..plan import PlannerSpec
from ..plan.route import plan_route
from ..travel.flown import flown_mission
from ..travel.mission import GlideSettings, Mission
from .commander import ClosedLoop, Command


@dataclass(frozen=True)
class Forecast:
    """A forecast on the plan's cells and when it was issued."""

    name: str
    issued: datetime
    grid: GridMap


@dataclass
class Replan:
    """A re-plan at the surface: when, from where, with which forecast, and the mission or why there is none."""
    t_s: float
    fix: tuple[float, float]
    forecast: str
    travel_time_s: float | None
    mission: Mission | None
    reason: str = ""


@dataclass
class Replanner:
    """Re-plans at every surfacing (every=None) or when `every` seconds have passed since the last re-plan."""

    mission: Mission
    forecasts: list[Forecast]  # the plan's own grid first, as issued at the mission start
    stops: tuple[tuple[int, int], ...]  # the via points still ahead, then the goal
    planner: PlannerSpec
    glide: GlideSettings
    start: datetime
    every: float | None = None
    replans: list[Replan] = field(default_factory=list)
    stopped_because: str | None = None

    def __post_init__(self) -> None:
        self.current = self.forecasts[0]
        self.pilot = self._pilot(self.mission, self.current)
        self.last = 0.0

    def _flow(self, forecast: Forecast) -> FlowField:
        """The forecast's currents with times from the mission start."""
        t0 = forecast.grid.time
        offset = 0.0 if forecast.grid.series is None or t0 is None else \
            (self.start - _utc(t0)).total_seconds()
        return FlowField.from_grid(forecast.grid, offset)

    def _pilot(self, mission: Mission, forecast: Forecast) -> ClosedLoop:
        limit = 5 * len(self.mission.waypoints) + 20  # counted over the whole run, as without re-planning
        return ClosedLoop(mission, self._flow(forecast), acceptance_m=0.5 * forecast.grid.cell_size_m,
                          max_surfacings=limit)

    def newest(self, t: float) -> Forecast:
        return newest(self.forecasts, self.start, t)

    def _due(self, k: int, t: float) -> bool:
        if k == 0:
            return False  # the plan was just made with the forecast in force at the start
        if self.every is not None and t - self.last < self.every - 1e-6:
            return False
        return self.newest(t) is not self.current

    def _replan(self, t: float, x: float, y: float) -> None:
        forecast = self.newest(t)
        self.last = t
        replan = replan_from(forecast, self.start, t, (x, y), self.stops, self.planner, self.glide)
        self.replans.append(replan)
        if replan.mission is not None:
            self.current = forecast
            self.pilot = self._pilot(replan.mission, forecast)

    def retarget(self, j: int) -> bool:
        """A re-planner makes for the goal by its own routes."""
        return False

    def issue(self, k: int, x: float, y: float, t: float) -> Command | None:
        self.stops = ahead(self.stops, self.current.grid, (x, y))
        if self._due(k, t):
            self._replan(t, x, y)
        command = self.pilot.issue(k, x, y, t)
        self.stopped_because = self.pilot.stopped_because
        return command


def newest(forecasts: list[Forecast], start: datetime, t: float) -> Forecast:
    """The newest forecast issued by mission time t (ties: the one given last)."""
    now = start + timedelta(seconds=t)
    issued = [(f.issued, i) for i, f in enumerate(forecasts) if f.issued <= now]
    return forecasts[max(issued)[1]] if issued else forecasts[0]


def ahead(stops: tuple[tuple[int, int], ...], grid: GridMap, fix: tuple[float, float]
          ) -> tuple[tuple[int, int], ...]:
    """The stops still to visit: a via point is visited when the vehicle surfaces within a cell of it (the pilot
    never passes one by, sim/commander.py); the goal always stays."""
    while len(stops) > 1 and np.hypot(*np.subtract(grid.cell_xy(stops[0]), fix)) <= grid.cell_size_m:
        stops = stops[1:]
    return stops


def replan_from(forecast: Forecast, start: datetime, t: float, fix: tuple[float, float],
                stops: tuple[tuple[int, int], ...], planner: PlannerSpec, glide: GlideSettings) -> Replan:
    """A new mission from the fix (at mission time t) through the via points still ahead to the goal in this
    forecast (its no-go zones kept), on the mission clock, its first waypoint the fix itself; a Replan without a
    mission says why there is none."""
    grid = forecast.grid.glidable_for(glide.min_water_m)
    cell = grid.cell_at(*fix)
    stops = stops[1:] if len(stops) > 1 and stops[0] == cell else stops
    if not grid.glidable[cell[1], cell[0]] or cell == stops[-1]:
        return Replan(t, fix, forecast.name, None, None, "no re-plan from here")
    depart = t + (0.0 if grid.series is None or grid.time is None else (start - _utc(grid.time)).total_seconds())
    try:
        path, _ = plan_route(grid, [cell, *stops], glide.speed_mps, planner, depart)
        _, mission = flown_mission(grid, path, glide)
    except PlanningError as exc:
        return Replan(t, fix, forecast.name, None, None, str(exc))
    return Replan(t, fix, forecast.name, mission.travel_time_s, _shifted(mission, t, fix))


def _utc(text: str) -> datetime:
    from ..timing import mission_start

    return mission_start(text, None)


def _shifted(mission: Mission, t: float, fix: tuple[float, float]) -> Mission:
    """The new mission on the mission clock, starting from the fix itself."""
    from dataclasses import replace

    w = mission.waypoints
    x = w.x_m.copy()
    y = w.y_m.copy()
    x[0], y[0] = fix
    lat, lon = w.lat, w.lon
    if mission.crs is not None:
        from ..ocean.geo import Projection

        flat, flon = Projection(mission.crs).latlon([fix[0]], [fix[1]])
        lat, lon = w.lat.copy(), w.lon.copy()
        lat[0], lon[0] = float(flat[0]), float(flon[0])
    return replace(mission, waypoints=replace(w, x_m=x, y_m=y, lat=lat, lon=lon, eta_s=w.eta_s + t))
