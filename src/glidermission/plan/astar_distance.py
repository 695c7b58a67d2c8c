"""The traditional A*: the shortest path by distance, timed afterwards under the velocity model."""

from __future__ import annotations

from ..ocean.gridmap import GridMap
from .astar import run_astar
from .astar import warm_up as warm_up
from .spec import PlannerSpec, Search


def search(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float, spec: PlannerSpec,
           depart_s: float = 0.0) -> Search:
    """The planner's search from start to goal: the cells and its effort."""
    return run_astar(grid, start, goal, speed, by_time=False, neighbours=spec.neighbours)
