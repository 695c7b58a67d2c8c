"""Which route a mission flies: the refined one where its glide cycles clear the seabed, else the graph's."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import PlanningError
from ..ocean.gridmap import GridMap
from ..plan.cellpath import CellPath, path_distance
from .mission import Mission, plan_mission
from .settings import GlideSettings


def flown_mission(grid: GridMap, path: CellPath, glide: GlideSettings) -> tuple[CellPath, Mission]:
    """The mission of a path, and the path it flies: a refined route whose cycles cannot all clear the seabed and
    stay in water is given up for the graph's route it came from (raises as plan_mission when that fails too)."""
    if path.line is None or path.algorithm == "levelset":
        return path, plan_mission(grid, path, glide)
    try:
        return path, plan_mission(grid, path, glide)
    except PlanningError:
        graph = replace(path, line=None, travel_time_s=path.graph_time_s,
                        distance_m=path_distance(grid, np.asarray(path.cells)))
        return graph, plan_mission(grid, graph, glide)
