"""plan.json: the plan as data, described by schemas/plan.schema.json."""

from __future__ import annotations

from typing import Any

from .. import __version__
from ..pipeline import PlanResult


def _path_section(result: PlanResult) -> dict[str, Any]:
    path = result.path
    doc: dict[str, Any] = {
        "path_cells": path.cells.tolist(),
        "path_xy_m": [list(result.grid.cell_xy((int(x), int(y)))) for x, y in path.cells],
    }
    if result.grid.lat is not None:
        doc["path_latlon"] = [list(result.grid.cell_latlon((int(x), int(y)))) for x, y in path.cells]
    return doc


def plan_document(result: PlanResult) -> dict[str, Any]:
    s = result.settings
    path = result.path
    grid = result.grid
    planner: dict[str, Any] = {"runtime_s": path.runtime_s, "expanded": int(path.expanded)}
    if path.iterations is not None:
        planner["iterations"] = int(path.iterations)
    doc: dict[str, Any] = {
        "glidermission_version": __version__,
        "algorithm": path.algorithm,
        "feasible": path.feasible,
        "travel_time_s": path.travel_time_s,
        "distance_m": path.distance_m,
        "infeasible_step": path.infeasible_step,
        **_path_section(result),
        "planner": planner,
        "grid": {"rows": grid.rows, "cols": grid.cols, "cell_size_m": grid.cell_size_m, "crs": grid.crs,
                 "x0_m": float(grid.x[0]), "y0_m": float(grid.y[0])},
        "inputs": {
            "grid": None if s.grid is None else str(s.grid),
            "mission": None if s.source is None else str(s.source),
            "start_cell": list(result.start),
            "goal_cell": list(result.goal),
            "speed_mps": s.speed_mps,
            "current_ratio": s.current_ratio,
            "neural": {"beta": s.neural_beta, "gamma": s.neural_gamma, "v": s.neural_v, "r": s.neural_r},
        },
    }
    return doc
