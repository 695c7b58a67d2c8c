"""plan.geojson: the route and its waypoints for any GIS (RFC 7946: lon, lat order)."""

from __future__ import annotations

from datetime import datetime
from typing import Any

from ..plan.zone_files import Zone
from ..travel import Mission
from .plan_json import mission_summary, waypoint_records


def zone_features(zones: tuple[Zone, ...]) -> list[dict[str, Any]]:
    """The no-go zones as they were read (holes kept)."""
    from shapely.geometry import mapping

    return [{"type": "Feature", "geometry": mapping(z.geometry),
             "properties": {"name": z.name, "kind": "no-go zone", "source": z.source}} for z in zones]


def plan_geojson(mission: Mission, start: datetime, zones: tuple[Zone, ...] = ()) -> dict[str, Any]:
    """The mission as GeoJSON features (route, waypoints, no-go zones) for any GIS viewer."""
    w = mission.waypoints
    records = waypoint_records(mission, start)
    route = {
        "type": "Feature",
        "geometry": {"type": "LineString",
                     "coordinates": [[round(float(lo), 8), round(float(la), 8)] for la, lo in zip(w.lat, w.lon)]},
        "properties": {"name": "route", **mission_summary(mission)},
    }
    points = [{
        "type": "Feature",
        "geometry": {"type": "Point", "coordinates": [round(r["lon"], 8), round(r["lat"], 8)]},
        "properties": {**{k: v for k, v in r.items() if k not in ("lat", "lon")}, "surfaced": bool(up)},
    } for r, up in zip(records, w.surfaced)]
    return {"type": "FeatureCollection", "features": [route, *points, *zone_features(zones)]}
