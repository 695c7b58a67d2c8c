"""plan.json: the plan as data, described by schemas/plan.schema.json."""

from __future__ import annotations

from datetime import datetime
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..pipeline import PlanResult
from ..travel import Mission
from .timing import iso


def _floats(values: np.ndarray | None, digits: int | None = None) -> list[float] | None:
    if values is None:
        return None
    array = np.asarray(values, dtype=float)
    return (np.round(array, digits) if digits is not None else array).tolist()


def _absolute(path) -> str | None:
    return None if path is None else str(Path(path).resolve())


def waypoint_records(mission: Mission, start) -> list[dict[str, Any]]:
    w = mission.waypoints
    records = []
    for i in range(len(w)):
        records.append({
            "index": i,
            "kind": w.kind[i],
            "lat": None if w.lat is None else float(w.lat[i]),
            "lon": None if w.lon is None else float(w.lon[i]),
            "x_m": float(w.x_m[i]),
            "y_m": float(w.y_m[i]),
            "dive_depth_m": float(w.dive_depth_m[i]),
            "heading_deg": float(w.heading_deg[i]),
            "course_deg": float(w.course_deg[i]),
            "eta_s": float(w.eta_s[i]),
            "eta_utc": iso(start, w.eta_s[i]),
            "leg": int(w.leg[i]),
        })
    return records


def mission_summary(mission: Mission) -> dict[str, Any]:
    dives = mission.waypoints.dive_depth_m[:-1]
    return {
        "waypoints": len(mission.waypoints),
        "legs": len(mission.legs.bounds),
        "inflection_points": len(mission.legs.bounds) + 1,
        "cycles": mission.cycle_count,
        "max_dive_depth_m": float(dives.max()) if dives.size else 0.0,
        "min_dive_depth_m": float(dives.min()) if dives.size else 0.0,
        "travel_time_s": mission.travel_time_s,
        "max_depth_m": mission.glide.max_depth_m,
        "bottom_clearance_m": mission.glide.bottom_clearance_m,
        "glide_ratio": mission.glide.glide_ratio,
    }


def plan_document(result: PlanResult, start: datetime) -> dict[str, Any]:
    s = result.settings
    path = result.path
    grid = result.grid
    planner: dict[str, Any] = {"runtime_s": path.runtime_s, "expanded": int(path.expanded)}
    if path.iterations is not None:
        planner["iterations"] = int(path.iterations)
    cells = [(int(x), int(y)) for x, y in path.cells]
    doc: dict[str, Any] = {
        "glidermission_version": __version__,
        "algorithm": path.algorithm,
        "feasible": path.feasible,
        "travel_time_s": path.travel_time_s,
        "distance_m": path.distance_m,
        "infeasible_step": path.infeasible_step,
        "start_time": iso(start),
        "path_cells": [list(c) for c in cells],
        "path_xy_m": [list(grid.cell_xy(c)) for c in cells],
        "path_latlon": None if grid.lat is None else [list(grid.cell_latlon(c)) for c in cells],
        "planner": planner,
        "grid": {"rows": grid.rows, "cols": grid.cols, "cell_size_m": grid.cell_size_m, "crs": grid.crs,
                 "x0_m": float(grid.x[0]), "y0_m": float(grid.y[0]), "time": grid.time},
        "inputs": {
            "grid": _absolute(s.grid),
            "currents": _absolute(s.currents),
            "bathymetry": _absolute(s.bathymetry),
            "bbox": None if s.bbox is None else list(s.bbox),
            "cell_size_m": s.cell_size_m,
            "time": s.time,
            "time_interp": s.time_interp,
            "current_depth": s.current_depth,
            "crs": s.crs,
            "mission": None if s.source is None else str(s.source),
            "start_cell": list(result.start),
            "goal_cell": list(result.goal),
            "speed_mps": s.speed_mps,
            "current_ratio": s.current_ratio,
            "neural": {"beta": s.neural_beta, "gamma": s.neural_gamma, "v": s.neural_v, "r": s.neural_r},
        },
        "summary": None,
        "waypoints": None,
        "trajectory": None,
    }
    mission = result.mission
    if mission is not None:
        t = mission.trajectory
        doc["summary"] = mission_summary(mission)
        doc["waypoints"] = waypoint_records(mission, start)
        doc["trajectory"] = {"t_s": _floats(t.t_s, 3), "x_m": _floats(t.x_m, 3), "y_m": _floats(t.y_m, 3),
                             "z_m": _floats(t.z_m, 4), "lat": _floats(t.lat, 8), "lon": _floats(t.lon, 8)}
    return doc
