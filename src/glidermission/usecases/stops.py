"""Where a mission must go, on the grid: its start, via points (given, or a survey's line ends) and goal snapped onto
glidable water, none of them inside a no-go zone."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from ..errors import OptionError
from ..ocean.gridmap import GridMap
from ..ocean.snap import Snap, snap_cell, snap_position
from ..plan.survey import lawn_mower
from ..plan.zone_files import Zone, read_zones
from ..plan.zones import check_outside
from .route_spec import Endpoint, RouteSpec

MAX_VIAS = 400


@dataclass(frozen=True)
class Stops:
    """The snapped start, via points in the order they are flown, and goal."""

    start: Snap
    vias: tuple[Snap, ...]
    goal: Snap

    @property
    def cells(self) -> list[tuple[int, int]]:
        return [self.start.cell, *(v.cell for v in self.vias), self.goal.cell]


def zones_of(paths: tuple[Path, ...]) -> tuple[Zone, ...]:
    """Every zone of every --avoid file."""
    return tuple(zone for path in paths for zone in read_zones(path))


def _resolve(grid: GridMap, endpoint: Endpoint, what: str, snap_m: float, zones: tuple[Zone, ...]) -> Snap:
    """A cell as given (exact), or the glidable cell of a lat/lon, else the nearest one within `snap_m`; refused
    inside a zone."""
    if endpoint.cell is not None:
        at = grid.cell_latlon(endpoint.cell) if 0 <= endpoint.cell[0] < grid.cols and \
            0 <= endpoint.cell[1] < grid.rows else None
        if zones and at is not None:
            check_outside(zones, f"{what} cell {endpoint.cell[0]},{endpoint.cell[1]} at", *at)
        return snap_cell(grid, endpoint.cell, what)
    if grid.crs is None and what.startswith("via"):
        raise OptionError(f"{what} is given as lat/lon but the grid has no crs; give the via points as cells in the "
                          "mission file: [route] via = [{ cell = [x, y] }]")
    if zones:
        check_outside(zones, what, *endpoint.latlon)
    return snap_position(grid, endpoint.latlon[0], endpoint.latlon[1], what, snap_m)


def _survey(grid: GridMap, route: RouteSpec) -> list[Endpoint]:
    if route.transect is None:
        if route.spacing_km is not None or route.lines is not None:
            raise OptionError("--spacing and --lines lay out a survey: give its first line with --transect")
        return []
    lines = 1 if route.lines is None else route.lines
    if route.spacing_km is None and lines > 1:
        raise OptionError("--transect with --lines above 1 needs --spacing KM between the lines")
    a, b = route.transect
    ends = lawn_mower(grid, a.latlon, b.latlon, route.spacing_km or 1.0, lines)
    return [Endpoint(latlon=p) for p in ends]


def resolve_stops(grid: GridMap, route: RouteSpec, zones: tuple[Zone, ...]) -> Stops:
    """The stops of the route, in the order given."""
    snap_m = route.snap_distance_m
    if not (snap_m >= 0 and math.isfinite(snap_m)):
        raise OptionError(f"--snap-distance must be zero or more metres; got {snap_m}")
    vias = [*route.via, *_survey(grid, route)]
    if len(vias) > MAX_VIAS:
        raise OptionError(f"{len(vias)} via points; at most {MAX_VIAS}: split the survey into missions")
    goal = route.goal
    if goal is None and vias:
        goal = vias.pop()
    if route.start is None:
        raise OptionError("no start given; pass --start LAT,LON or --start-cell X,Y")
    if goal is None:
        raise OptionError("no goal given; pass --goal LAT,LON or --goal-cell X,Y (or via points, the last of them "
                          "the goal)")
    return Stops(start=_resolve(grid, route.start, "start", snap_m, zones),
                 vias=tuple(_resolve(grid, v, f"via {i + 1}", snap_m, zones) for i, v in enumerate(vias)),
                 goal=_resolve(grid, goal, "goal", snap_m, zones))
