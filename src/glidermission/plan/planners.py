"""The planners behind one interface: a registry from name to planner, each returning a timed CellPath."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from types import ModuleType

from ..errors import Infeasible, OptionError, PlanningError
from ..ocean.gridmap import GridMap
from . import astar, astar_distance, neural
from .cellpath import CellPath, timed
from .moves import neighbourhood
from .spec import PlannerSpec, Search


@dataclass(frozen=True)
class Planner:
    """A search (grid, start, goal, speed, spec) → Search, and the loader of its compiled kernels."""

    search: Callable[[GridMap, tuple[int, int], tuple[int, int], float, PlannerSpec, float], Search]
    warm_up: Callable[[], None]


def _planner(module: ModuleType) -> Planner:
    return Planner(search=module.search, warm_up=module.warm_up)


PLANNERS: dict[str, Planner] = {"astar": _planner(astar), "neural": _planner(neural),
                                "astar-distance": _planner(astar_distance)}
ALGORITHMS = tuple(PLANNERS)


def check_spec(spec: PlannerSpec) -> None:
    if spec.algorithm not in PLANNERS:
        raise OptionError(f"unknown algorithm '{spec.algorithm}'; choose one of {', '.join(ALGORITHMS)}")
    neighbourhood(spec.neighbours)
    if spec.algorithm == "neural":
        neural.NeuralParams.of(spec)


def check_cell(grid: GridMap, cell: tuple[int, int], what: str) -> None:
    x, y = cell
    if not (0 <= x < grid.cols and 0 <= y < grid.rows):
        raise PlanningError(
            f"{what} cell {x},{y} is outside the grid (columns 0..{grid.cols - 1}, rows 0..{grid.rows - 1})"
        )
    if not grid.water[y, x]:
        raise PlanningError(f"{what} cell {x},{y} is on land (depth {grid.depth[y, x]:g} m); choose a water cell")


def _unreachable(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float,
                 algorithm: str) -> PlanningError | Infeasible:
    where = f"from cell {start[0]},{start[1]} to cell {goal[0]},{goal[1]}"
    if astar_distance.search(grid, start, goal, speed, PlannerSpec(neighbours=32)).cells is None:
        return PlanningError(f"no path {where}: land separates them; choose a goal in the same body of water")
    return Infeasible(
        f"no feasible path {where} with {algorithm}: the currents are stronger than the vehicle's "
        f"{speed:g} m/s on every way through; raise --speed or pick another goal"
    )


def plan_path(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float,
              spec: PlannerSpec | None = None, depart_s: float = 0.0) -> CellPath:
    """Plan from start to goal, departing `depart_s` after the first snapshot where the currents change in time;
    raise PlanningError when no path exists, saying why."""
    spec = spec or PlannerSpec()
    check_spec(spec)
    if not (speed > 0.0 and math.isfinite(speed)):
        raise OptionError(f"--speed must be a positive number of m/s; got {speed}")
    check_cell(grid, start, "start")
    check_cell(grid, goal, "goal")
    planner = PLANNERS[spec.algorithm]
    planner.warm_up()
    began = time.perf_counter()
    found = planner.search(grid, start, goal, speed, spec, depart_s)
    runtime = time.perf_counter() - began
    if found.cells is None:
        raise _unreachable(grid, start, goal, speed, spec.algorithm)
    path = timed(grid, spec.algorithm, found.cells, speed, runtime, found.expanded, found.iterations,
                 spec.neighbours, depart_s)
    if grid.series is not None and path.feasible:
        from .fifo import check_fifo

        arrive = depart_s + path.travel_time_s
        path = replace(path, fifo=check_fifo(grid, path.cells, speed, spec.neighbours, depart_s, arrive))
    return path
