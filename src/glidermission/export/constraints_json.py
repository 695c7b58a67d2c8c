"""What the route was held to, in plan.json: the no-go zones (as GeoJSON geometries, with their names), the via points
and their order, and the stretches between them with their times (a part of the plan.json codec,
export/plan_json.py)."""

from __future__ import annotations

from datetime import datetime
from pathlib import Path
from typing import Any

from ..errors import InputFileError
from ..files import MB, loads, read_text
from ..ocean.gridmap import GridMap
from ..ocean.snap import Snap
from ..plan.route import Stretch
from ..plan.zone_files import Zone
from ..timing import iso


def zone_records(zones: tuple[Zone, ...]) -> list[dict[str, Any]]:
    """The zones as plan.json keeps them: name, file, GeoJSON geometry."""
    from shapely.geometry import mapping

    return [{"name": z.name, "source": z.source, "geometry": mapping(z.geometry)} for z in zones]


def read_zone_records(records: list[dict[str, Any]]) -> tuple[Zone, ...]:
    """The zones `zone_records` wrote."""
    from shapely.geometry import shape

    return tuple(Zone(name=r["name"], source=r["source"], geometry=shape(r["geometry"])) for r in records)


def plan_zones(path: Path) -> tuple[Zone, ...]:
    """The no-go zones of a plan.json, without reading the grid beside it (none where there is no plan.json: a
    folder of mission files only)."""
    from shapely.errors import ShapelyError

    try:
        doc = loads(read_text(path, 64 * MB, "plan.json"))
    except FileNotFoundError:
        return ()
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise InputFileError(f"{path}: not a readable plan.json ({exc})") from None
    try:
        return read_zone_records(doc.get("zones") or [] if isinstance(doc, dict) else [])
    except (KeyError, TypeError, ValueError, AttributeError, ShapelyError) as exc:
        raise InputFileError(f"{path}: zones: not the zones glidermission writes ({exc}); re-run 'glidermission "
                             "plan'") from None


def via_records(vias: tuple[Snap, ...], grid: GridMap) -> list[dict[str, Any]]:
    """The via points: cell, its centre's lat/lon, and how far it was moved onto glidable water."""
    out = []
    for v in vias:
        at = grid.cell_latlon(v.cell)
        out.append({"cell": list(v.cell), "lat": None if at is None else at[0], "lon": None if at is None else at[1],
                    "distance_m": v.distance_m, "moved_from": v.moved_from})
    return out


def read_via_records(records: list[dict[str, Any]]) -> tuple[Snap, ...]:
    """The via points `via_records` wrote."""
    return tuple(Snap(cell=(int(r["cell"][0]), int(r["cell"][1])), distance_m=float(r["distance_m"]),
                      moved_from=r["moved_from"]) for r in records)


def stretch_records(stretches: tuple[Stretch, ...], start: datetime) -> list[dict[str, Any]]:
    """Each stretch with its departure and arrival, seconds after the start and UTC."""
    return [{"to": s.to, "start_cell": list(s.start), "end_cell": list(s.end), "depart_s": s.depart_s,
             "arrive_s": s.arrive_s, "travel_time_s": s.travel_time_s, "arrive_utc": iso(start, s.arrive_s)}
            for s in stretches]


def read_stretch_records(records: list[dict[str, Any]]) -> tuple[Stretch, ...]:
    """The stretches `stretch_records` wrote."""
    return tuple(Stretch(to=r["to"], start=tuple(r["start_cell"]), end=tuple(r["end_cell"]),
                         depart_s=float(r["depart_s"]), travel_time_s=float(r["travel_time_s"])) for r in records)
