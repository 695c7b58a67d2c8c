"""plan.mcap: the plan for Foxglove: route on the map, waypoints at their ETAs, the 3-D sawtooth, fields."""

from __future__ import annotations

import json
import math
from datetime import datetime
from pathlib import Path

import numpy as np

from ..ocean.gridmap import GridMap
from ..plan.cellpath import CellPath
from ..travel.mission import Mission
from .foxglove import (
    arrows,
    color,
    command_message,
    entity,
    enu_transform,
    grid_message,
    line_strip,
    location_fix,
    log_entry,
    spheres,
    subsample,
)
from .mcap_log import McapLog, ns_at, stamp
from .snapshots import currents_of, mission_snapshots

ARROWS_ACROSS = 40


def write_plan_mcap(grid: GridMap, cell_path: CellPath, mission: Mission, start: datetime, geojson: dict,
                    path: Path) -> None:
    """Write the plan log; every message uses one of the schemas in schemas/mcap/."""
    t0 = ns_at(start, 0.0)
    log = McapLog(path)
    for topic, schema in (("/plan/summary", "glidermission.Summary"), ("/plan/route", "foxglove.GeoJSON"),
                          ("/plan/waypoints", "foxglove.LocationFix"),
                          ("/plan/yo_tops", "foxglove.LocationFix"), ("/tf", "foxglove.FrameTransform"),
                          ("/plan/trajectory", "foxglove.SceneUpdate"), ("/environment/currents", "foxglove.Grid"),
                          ("/environment/bathymetry", "foxglove.Grid"), ("/plan/commands", "glidermission.Command"),
                          ("/log", "foxglove.Log")):
        log.topic(topic, schema)
    shallowest, deepest = mission.dive_range_m
    log.write("/plan/summary", t0, {
        "timestamp": stamp(t0), "algorithm": cell_path.algorithm, "travel_time_s": mission.travel_time_s,
        "distance_m": cell_path.distance_m, "waypoints": len(mission.waypoints), "legs": len(mission.legs.bounds),
        "max_dive_depth_m": deepest, "min_dive_depth_m": shallowest,
        "speed_mps": mission.glide.speed_mps, "start_time": start.isoformat().replace("+00:00", "Z")})
    log.write("/plan/route", t0, {"geojson": json.dumps(geojson)})
    log.write("/log", t0, log_entry(t0, f"{cell_path.algorithm}: {len(mission.waypoints)} waypoints, travel time "
                                        f"{mission.travel_time_s:.0f} s, dives {shallowest:.1f}-{deepest:.1f} m"))
    # the local ENU frame: metres east/north of the start, up positive
    w = mission.waypoints
    ox, oy = float(w.x_m[0]), float(w.y_m[0])
    log.write("/tf", t0, enu_transform(t0))
    t = mission.trajectory
    rows, cols = subsample(grid.shape, ARROWS_ACROSS)
    gx, gy = np.meshgrid(grid.x[cols] - ox, grid.y[rows] - oy)
    su, sv = grid.u[np.ix_(rows, cols)], grid.v[np.ix_(rows, cols)]
    scale = 0.5 * grid.cell_size_m * max(1, math.ceil(max(grid.shape) / ARROWS_ACROSS)) / max(grid.max_current, 1e-9)
    log.write("/plan/trajectory", t0, {"deletions": [], "entities": [
        entity(t0, "sawtooth", lines=[line_strip(t.x_m - ox, t.y_m - oy, -t.z_m, color(0.1, 0.8, 0.2))]),
        entity(t0, "waypoints", spheres=spheres(w.x_m - ox, w.y_m - oy, np.zeros(len(w)),
                                                0.2 * grid.cell_size_m, color(1.0, 0.8, 0.0))),
        entity(t0, "currents", arrows=arrows(gx.ravel(), gy.ravel(), su.ravel(), sv.ravel(), scale,
                                             color(0.3, 0.5, 1.0, 0.8))),
    ]})
    corner_x = float(grid.x[0]) - grid.cell_size_m / 2 - ox
    corner_y = float(grid.y[0]) - grid.cell_size_m / 2 - oy
    for offset, snapshot in mission_snapshots(grid, cell_path):  # the field as the mission meets it
        ns, (u, v) = ns_at(start, offset), currents_of(grid, snapshot)
        log.write("/environment/currents", ns, grid_message(ns, corner_x, corner_y, grid.cell_size_m, {"u": u, "v": v}))
    filled = np.zeros(grid.shape) if grid.filled is None else (grid.filled & grid.water).astype(float)
    log.write("/environment/bathymetry", t0, grid_message(t0, corner_x, corner_y, grid.cell_size_m,
                                                          {"depth": grid.depth, "glidable": grid.glidable.astype(float),
                                                           "filled_currents": filled}))
    for i in range(len(w)):
        ns = ns_at(start, w.eta_s[i])
        top = 0.0 if w.surfaced[i] else mission.glide.climb_depth_m  # a yo's top lies underwater
        log.write("/plan/waypoints" if top == 0 else "/plan/yo_tops", ns,
                  location_fix(ns, w.lat[i], w.lon[i], altitude=-top, heading_deg=w.heading_deg[i]))
        if i < len(w) - 1:
            log.write("/plan/commands", ns, command_message(ns, i, i + 1, w.heading_deg[i], w.dive_depth_m[i],
                                                            w.eta_s[i], w.lat[i], w.lon[i]))
    log.finish()


