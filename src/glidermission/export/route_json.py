"""The planned route in plan.json: the path cells, the planner's figures and the line of any heading it is flown
along, written and read back (a part of the plan.json codec, export/plan_json.py)."""

from __future__ import annotations

from dataclasses import asdict
from typing import Any

import numpy as np

from ..ocean.geo import Projection
from ..ocean.gridmap import GridMap
from ..plan.cellpath import CellPath, Line
from ..plan.spec import PlannerSpec
from .json_arrays import as_array, as_list


def _line(line: Line | None, grid: GridMap) -> dict[str, Any] | None:
    if line is None:
        return None
    lat, lon = (None, None) if grid.crs is None else Projection(grid.crs).latlon(line.x_m, line.y_m)
    return {"x_m": as_list(line.x_m), "y_m": as_list(line.y_m), "lat": as_list(lat), "lon": as_list(lon),
            "time_s": as_list(line.time_s), "turns": [int(k) for k in line.turns], "vias": list(line.vias)}


def route_record(path: CellPath, grid: GridMap, spec: PlannerSpec) -> dict[str, Any]:
    """The route's keys of plan.json."""
    planner: dict[str, Any] = {"runtime_s": path.runtime_s, "expanded": int(path.expanded),
                               "graph_time_s": path.graph_time_s, "spec": asdict(spec)}
    if path.iterations is not None:
        planner["iterations"] = int(path.iterations)
    if path.corridor_cells is not None:
        planner["corridor_cells"] = int(path.corridor_cells)
    if path.fifo is not None:
        planner["fifo"] = {**asdict(path.fifo), "worst_gain_s": None if not np.isfinite(path.fifo.worst_gain_s)
                           else path.fifo.worst_gain_s}
    cells = [(int(x), int(y)) for x, y in path.cells]
    return {
        "algorithm": path.algorithm,
        "feasible": path.feasible,
        "travel_time_s": path.travel_time_s,
        "distance_m": path.distance_m,
        "infeasible_step": path.infeasible_step,
        "path_cells": [list(c) for c in cells],
        "path_vias": list(path.vias),
        "path_xy_m": [list(grid.cell_xy(c)) for c in cells],
        "path_latlon": None if grid.lat is None else [list(grid.cell_latlon(c)) for c in cells],
        "planner": planner,
        "route_line": _line(path.line, grid),
    }


def read_route(doc: dict[str, Any], planner: PlannerSpec, depart_s: float) -> CellPath:
    """The CellPath a plan.json holds."""
    p, line = doc["planner"], doc.get("route_line")
    cells = np.asarray(doc["path_cells"], dtype=np.int64).reshape(-1, 2)
    return CellPath(algorithm=doc["algorithm"], neighbours=planner.neighbours, cells=cells,
                    travel_time_s=doc["travel_time_s"], distance_m=float(doc["distance_m"]),
                    runtime_s=float(p["runtime_s"]), expanded=int(p["expanded"]), iterations=p.get("iterations"),
                    infeasible_step=doc["infeasible_step"], graph_time_s=p.get("graph_time_s"), depart_s=depart_s,
                    line=None if line is None else Line(*(as_array(line[k]) for k in ("x_m", "y_m", "time_s")),
                                                        turns=np.asarray(line["turns"], dtype=np.int64),
                                                        vias=tuple(line.get("vias", ()))),
                    vias=tuple(doc.get("path_vias", ())), corridor_cells=p.get("corridor_cells"))
