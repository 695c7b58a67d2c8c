"""The `[route]` section: where the mission starts and ends, what it must visit on the way (via points, a lawn-mower
survey) and what it must keep out of (no-go zones), from the command line or the mission file."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import OptionError

VIA_ORDERS = ("as-given", "best")


@dataclass(frozen=True)
class Endpoint:
    """A start, goal or via point: a grid cell (x, y), or a geographic position snapped to the nearest water cell."""

    cell: tuple[int, int] | None = None
    latlon: tuple[float, float] | None = None


@dataclass(frozen=True)
class RouteSpec:
    """Start, goal, how far they may be moved onto glidable water, departures; via points (in order, or the best
    order), a lawn-mower survey that makes them, and no-go zone files."""
    start: Endpoint | None = None
    goal: Endpoint | None = None  # None with via points: the last via point is the goal
    depart_window: str | None = None  # "START/END": plan every departure in it (time-varying currents)
    depart_step: str = "6h"
    snap_distance_m: float = 5000.0  # how far a start or goal off glidable water is moved onto it
    via: tuple[Endpoint, ...] = ()
    via_order: str = "as-given"
    transect: tuple[Endpoint, Endpoint] | None = None  # the first survey line, from one end to the other
    spacing_km: float | None = None
    lines: int | None = None
    avoid: tuple[Path, ...] = ()


def parse_cell(text: str, what: str) -> Endpoint:
    """X,Y as a cell endpoint."""
    match = re.fullmatch(r"\s*(-?\d+)\s*,\s*(-?\d+)\s*", text or "")
    if not match:
        raise OptionError(f"{what} '{text}' is not a cell; write it as X,Y (0-based column,row), e.g. 3,7")
    return Endpoint(cell=(int(match.group(1)), int(match.group(2))))


def parse_latlon(text: str, what: str) -> Endpoint:
    """LAT,LON as a position endpoint, with a hint when the two look swapped."""
    parts = (text or "").split(",")
    try:
        lat, lon = (float(p) for p in parts)
    except ValueError:
        raise OptionError(f"{what} '{text}' is not a position; write it as LAT,LON in degrees, e.g. 23.5,122.1") \
            from None
    if not (math.isfinite(lat) and math.isfinite(lon)):
        raise OptionError(f"{what} '{text}': latitude and longitude must be numbers of degrees")
    if not -90.0 <= lat <= 90.0:
        hint = f"; the order is LAT,LON: did you mean {lon:g},{lat:g}?" if -90.0 <= lon <= 90.0 else ""
        raise OptionError(f"{what} '{text}': latitude {lat:g} is not within -90..90 degrees{hint}")
    return Endpoint(latlon=(lat, lon))


def parse_vias(values: list, what: str = "--via") -> tuple[Endpoint, ...]:
    """Repeated LAT,LON (command line) or a list of {lat, lon} / {cell} (mission file)."""
    return tuple(parse_latlon(v, what) if isinstance(v, str) else file_endpoint(v, what) for v in values)


def parse_transect(value: Any, what: str = "--transect") -> tuple[Endpoint, Endpoint]:
    """The first survey line's two ends."""
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise OptionError(f"{what}: give the first line's two ends, LAT,LON LAT,LON")
    a, b = parse_vias(list(value), what)
    if a.latlon is None or b.latlon is None:
        raise OptionError(f"{what}: give the line's ends as lat/lon; a survey is laid out in kilometres")
    return a, b


def parse_via_order(value: str, what: str = "--via-order") -> str:
    """as-given or best."""
    text = str(value).strip().lower()
    if text not in VIA_ORDERS:
        raise OptionError(f"{what} must be as-given (the order listed) or best (the fastest order); got '{value}'")
    return text


def file_endpoint(value: Any, what: str) -> Endpoint:
    """{lat = …, lon = …} or {cell = [x, y]} of the mission file."""
    if isinstance(value, dict) and "cell" in value:
        return Endpoint(cell=(int(value["cell"][0]), int(value["cell"][1])))
    if isinstance(value, dict):
        return Endpoint(latlon=(float(value["lat"]), float(value["lon"])))
    raise OptionError(f"{what}: give {{lat = …, lon = …}} or {{cell = [x, y]}}")


ROUTE_PARSERS = {
    ("route", "start"): file_endpoint,
    ("route", "goal"): file_endpoint,
    ("route", "via"): parse_vias,
    ("route", "transect"): parse_transect,
    ("route", "via_order"): parse_via_order,
    ("route", "avoid"): lambda value, what: tuple(Path(v) for v in value),
}
