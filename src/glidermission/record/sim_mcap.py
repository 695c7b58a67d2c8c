"""sim.mcap: a simulated run for Foxglove: its sea, fixes and track on the map, the 3-D track, misses, events."""

from __future__ import annotations

import json
from collections.abc import Sequence
from datetime import datetime
from pathlib import Path

import numpy as np

from ..export.geojson import zone_features
from ..ocean.flow import FlowField
from ..ocean.geo import Projection
from ..ocean.gridmap import GridMap
from ..sim.replanner import Replan
from ..sim.run import SimRun
from ..travel.mission import Mission
from .foxglove import (
    ERROR,
    INFO,
    WARNING,
    color,
    command_message,
    entity,
    enu_transform,
    grid_message,
    line_strip,
    location_fix,
    log_entry,
    stamp,
)
from .mcap_log import McapLog, ns_at

LEVELS = {"grounded": ERROR, "beached": ERROR, "left_grid": ERROR, "timed_out": WARNING, "stopped": WARNING}


TRACK_POINTS = 5000  # the flown track on the map, evenly thinned


def write_sim_mcap(mission: Mission, run: SimRun, replans: Sequence[Replan], start: datetime, truth: FlowField,
                   forecast: GridMap, path: Path, zones: tuple = ()) -> None:
    """The run for Foxglove: the sea it was flown in (/environment/*, as in plan.mcap), the flown track and fixes
    on the map and in 3-D, each surfacing's miss as a series, the commands, re-plans and events."""
    log = McapLog(path)
    for topic, schema in (("/sim/fixes", "foxglove.LocationFix"), ("/sim/yo_tops", "foxglove.LocationFix"),
                          ("/tf", "foxglove.FrameTransform"),
                          ("/sim/track", "foxglove.SceneUpdate"), ("/sim/flown", "foxglove.GeoJSON"),
                          ("/sim/miss", "glidermission.Miss"), ("/sim/commands", "glidermission.Command"),
                          ("/environment/currents", "foxglove.Grid"), ("/environment/bathymetry", "foxglove.Grid"),
                          ("/environment/forecast_currents", "foxglove.Grid"),
                          ("/sim/replans", "foxglove.GeoJSON"), ("/plan/zones", "foxglove.GeoJSON"),
                          ("/log", "foxglove.Log")):
        log.topic(topic, schema)
    t0 = ns_at(start, 0.0)
    plan = mission.waypoints
    ox, oy = float(plan.x_m[0]), float(plan.y_m[0])
    log.write("/tf", t0, enu_transform(t0))
    if zones:  # the no-go zones the plan and its re-plans kept out of
        log.write("/plan/zones", t0, {"geojson": json.dumps({"type": "FeatureCollection",
                                                             "features": zone_features(zones)})})
    corner_x, corner_y = truth.x0 - truth.cell / 2 - ox, truth.y0 - truth.cell / 2 - oy
    for i, when in enumerate(truth.times_s):  # the truth's surface currents at each of its times
        ns = ns_at(start, max(float(when), 0.0))
        log.write("/environment/currents", ns, grid_message(ns, corner_x, corner_y, truth.cell, {
            "u": truth.u[i, 0] * truth.scale, "v": truth.v[i, 0] * truth.scale}))
    log.write("/environment/bathymetry", t0, grid_message(t0, corner_x, corner_y, truth.cell, {"depth": truth.depth}))
    if forecast.shape == truth.depth.shape:
        log.write("/environment/forecast_currents", t0, grid_message(t0, corner_x, corner_y, truth.cell,
                                                                     {"u": forecast.u, "v": forecast.v}))
    projection = None if mission.crs is None else Projection(mission.crs)
    if projection is not None:
        keep = np.unique(np.linspace(0, len(run.trace.t_s) - 1, TRACK_POINTS).round().astype(int))
        lat, lon = projection.latlon(run.trace.x_m[keep], run.trace.y_m[keep])
        end_ns = ns_at(start, run.duration_s)
        line = np.stack([lon, lat], -1).tolist()
        flown = {"type": "Feature", "geometry": {"type": "LineString", "coordinates": line},
                 "properties": {"outcome": run.outcome, "arrived": run.arrived}}
        log.write("/sim/flown", end_ns, {"geojson": json.dumps(flown)})
    for f in run.surfacings:
        ns = ns_at(start, f.t_s)
        log.write("/sim/miss", ns, {"timestamp": stamp(ns), "cycle": int(f.index), "miss_m": float(f.error_m),
                                    "target": int(f.planned_index)})
    p = mission.trajectory
    t = run.trace
    end = ns_at(start, run.duration_s)
    log.write("/sim/track", end, {"deletions": [], "entities": [
        entity(end, "planned", lines=[line_strip(p.x_m - ox, p.y_m - oy, -p.z_m, color(0.6, 0.6, 0.6, 0.7))]),
        entity(end, "flown", lines=[line_strip(t.x_m - ox, t.y_m - oy, -t.z_m, color(1.0, 0.3, 0.2))]),
    ]})
    fixes_lat = fixes_lon = [None] * len(run.surfacings)
    if projection is not None:
        fixes_lat, fixes_lon = (np.atleast_1d(a).tolist() for a in projection.latlon(
            np.array([s.x_m for s in run.surfacings]), np.array([s.y_m for s in run.surfacings])))
    for s, lat, lon in zip(run.surfacings, fixes_lat, fixes_lon):
        ns = ns_at(start, s.t_s)
        c = s.command
        if lat is not None:  # a fix at a surfacing; a yo's top underwater has none (where the vehicle really was)
            top = 0.0 if s.surfaced else mission.glide.climb_depth_m
            log.write("/sim/fixes" if s.surfaced else "/sim/yo_tops", ns,
                      location_fix(ns, lat, lon, altitude=-top, heading_deg=None if c is None else c.heading_deg))
        if c is not None:
            log.write("/sim/commands", ns, command_message(ns, s.index, c.target, c.heading_deg, c.dive_depth_m,
                                                           s.t_s, lat, lon))
    for r in replans:  # each re-planned route, from the moment it was made
        w = None if r.mission is None else r.mission.waypoints
        if w is None or w.lat is None:
            continue
        ns = ns_at(start, r.t_s)
        line = np.stack([w.lon, w.lat], -1).tolist()
        feature = {"type": "Feature", "geometry": {"type": "LineString", "coordinates": line},
                   "properties": {"forecast": r.forecast, "travel_time_s": r.travel_time_s, "t_s": r.t_s}}
        log.write("/sim/replans", ns, {"geojson": json.dumps(feature)})
        log.write("/log", ns, log_entry(ns, f"re-planned with {r.forecast}: {r.travel_time_s:.0f} s to go",
                                        INFO, "simulate"))
    for event in run.events:
        ns = ns_at(start, event.t_s)
        log.write("/log", ns, log_entry(ns, event.message, LEVELS.get(event.kind, INFO), "simulate"))
    log.write("/log", end, log_entry(end, f"{run.outcome}: final error {run.final_error_m:.0f} m after "
                                          f"{run.duration_s:.0f} s (plan {mission.travel_time_s:.0f} s)",
                                     INFO, "simulate"))
    log.finish()
