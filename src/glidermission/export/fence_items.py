"""No-go zones as a MAVLink geofence (mission type FENCE): each zone's outline as
MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION items, param 1 = the polygon's vertex count, in the global frame. A
fence has no holes, so a zone's holes are left out (the fence is the stricter)."""

from __future__ import annotations

import numpy as np

from ..errors import PlanningError
from ..plan.zone_files import Zone
from ..plan.zones import zone_polygons
from .mavlink_items import MissionItem

MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION = 5002
MAV_FRAME_GLOBAL = 0
MAV_MISSION_TYPE_FENCE = 1


def fence_items(zones: tuple[Zone, ...]) -> list[MissionItem]:
    """The zones' outlines, one polygon after another (the closing vertex not repeated)."""
    items: list[MissionItem] = []
    for zone in zones:
        for rings in zone_polygons(zone):
            outline = rings[0][:-1]
            for lon, lat in outline:
                items.append(MissionItem(len(items), MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION, MAV_FRAME_GLOBAL,
                                         (float(len(outline)), 0.0, 0.0, 0.0), float(lat), float(lon), 0.0))
    return items


def fence_polygons(items: list[MissionItem]) -> list[np.ndarray]:
    """The exclusion polygons a fence holds, (n, 2) lon/lat each; refused when the vertex counts do not add up."""
    polygons, k = [], 0
    while k < len(items):
        first = items[k]
        if first.command != MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION:
            raise PlanningError(f"fence item {first.seq}: command {first.command} is not an exclusion polygon's "
                                "vertex (5002)")
        n = int(first.params[0])
        run = items[k:k + n]
        if n < 3 or len(run) < n or any(int(i.params[0]) != n or i.command != first.command for i in run):
            raise PlanningError(f"fence item {first.seq}: a polygon of {n} vertices, but the items do not hold them")
        polygons.append(np.array([[i.lon, i.lat] for i in run]))
        k += n
    return polygons
