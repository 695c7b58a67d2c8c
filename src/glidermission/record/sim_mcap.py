"""sim.mcap: a simulated run for Foxglove: fixes on the map, the flown 3-D track, commands and events."""

from __future__ import annotations

import math
from datetime import datetime
from pathlib import Path

from ..sim.planned import PlannedMission
from ..sim.run import SimRun
from .foxglove import color, entity, enu_transform, line_strip
from .mcap_log import McapLog, ns_at, stamp

LEVELS = {"grounded": 4, "beached": 4, "left_grid": 4, "timed_out": 3, "stopped": 3}


def write_sim_mcap(plan: PlannedMission, run: SimRun, document: dict, start: datetime, path: Path) -> None:
    log = McapLog(path)
    for topic, schema in (("/sim/fixes", "foxglove.LocationFix"), ("/tf", "foxglove.FrameTransform"),
                          ("/sim/track", "foxglove.SceneUpdate"), ("/sim/commands", "glidermission.Command"),
                          ("/log", "foxglove.Log")):
        log.topic(topic, schema)
    t0 = ns_at(start, 0.0)
    ox, oy = float(plan.x_m[0]), float(plan.y_m[0])
    log.write("/tf", t0, enu_transform(t0))
    p = plan.trajectory
    t = run.trace
    end = ns_at(start, run.duration_s)
    log.write("/sim/track", end, {"deletions": [], "entities": [
        entity(end, "planned", lines=[line_strip(p["x_m"] - ox, p["y_m"] - oy, -p["z_m"], color(0.6, 0.6, 0.6, 0.7))]),
        entity(end, "flown", lines=[line_strip(t.x_m - ox, t.y_m - oy, -t.z_m, color(1.0, 0.3, 0.2))]),
    ]})
    for s in document["surfacings"]:
        ns = ns_at(start, s["t_s"])
        if s["actual"]["lat"] is not None:
            c = s["command"]
            fix = {"timestamp": stamp(ns), "frame_id": "wgs84", "latitude": s["actual"]["lat"],
                   "longitude": s["actual"]["lon"], "altitude": 0.0, "position_covariance": [0.0] * 9,
                   "position_covariance_type": 0}
            if c is not None:
                fix["heading"] = math.radians(c["heading_deg"])
            log.write("/sim/fixes", ns, fix)
        if s["command"] is not None:
            c = s["command"]
            log.write("/sim/commands", ns, {
                "timestamp": stamp(ns), "waypoint": s["index"], "target": c["target"], "heading_deg": c["heading_deg"],
                "dive_depth_m": c["dive_depth_m"], "eta_s": s["t_s"],
                "latitude": s["actual"]["lat"] if s["actual"]["lat"] is not None else 0.0,
                "longitude": s["actual"]["lon"] if s["actual"]["lon"] is not None else 0.0})
    for event in run.events:
        ns = ns_at(start, event["t_s"])
        log.write("/log", ns, {"timestamp": stamp(ns), "level": LEVELS.get(event["kind"], 2), "name": "simulate",
                               "file": "", "line": 0, "message": event["message"]})
    log.write("/log", end, {"timestamp": stamp(end), "level": 2, "name": "simulate", "file": "", "line": 0,
                            "message": f"{run.outcome}: final error {run.final_error_m:.0f} m after "
                                       f"{run.duration_s:.0f} s (plan {plan.travel_time_s:.0f} s)"})
    log.finish()
