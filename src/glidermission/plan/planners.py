"""The planners behind one interface: a registry from name to planner, each returning a timed CellPath."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from types import ModuleType

import numpy as np

from ..errors import Infeasible, OptionError, PlanningError
from ..ocean.gridmap import GridMap
from . import astar, astar_distance, coarse, levelset, neural
from .cellpath import CellPath, any_heading_line, timed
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
                                "astar-distance": _planner(astar_distance), "levelset": _planner(levelset)}
ALGORITHMS = tuple(PLANNERS)


def check_spec(spec: PlannerSpec) -> None:
    """Refuse an unknown planner, move set or neural parameter before anything is read."""
    if spec.algorithm not in PLANNERS:
        raise OptionError(f"unknown algorithm '{spec.algorithm}'; choose one of {', '.join(ALGORITHMS)}")
    neighbourhood(spec.neighbours)
    if spec.coarse_to_fine not in ("auto", "on", "off"):
        raise OptionError(f"--coarse-to-fine must be auto, on or off; got '{spec.coarse_to_fine}'")
    if spec.coarse_to_fine == "on" and spec.algorithm not in coarse.COARSE_ALGORITHMS:
        raise OptionError(f"--coarse-to-fine on works with {' and '.join(coarse.COARSE_ALGORITHMS)}, not "
                          f"{spec.algorithm}; leave it out")
    if spec.algorithm == "neural":
        neural.NeuralParams.of(spec)


def check_cell(grid: GridMap, cell: tuple[int, int], what: str) -> None:
    """Refuse a start or goal cell outside the grid, on land or in water too shallow to glide."""
    x, y = cell
    if not (0 <= x < grid.cols and 0 <= y < grid.rows):
        raise PlanningError(
            f"{what} cell {x},{y} is outside the grid (columns 0..{grid.cols - 1}, rows 0..{grid.rows - 1})"
        )
    if not grid.water[y, x]:
        raise PlanningError(f"{what} cell {x},{y} is on land (depth {grid.depth[y, x]:g} m); choose a water cell")
    if grid.nogo is not None and grid.nogo[y, x]:
        raise PlanningError(f"{what} cell {x},{y} is in a no-go zone (--avoid); choose a cell outside it")
    if not grid.glidable[y, x]:
        raise PlanningError(f"{what} cell {x},{y} is in {grid.depth[y, x]:.1f} m of water, shallower than the "
                            f"{grid.min_depth_m:g} m one glide cycle needs (bottom clearance + minimum dive); choose "
                            "a deeper cell")


def _component(mask: np.ndarray, cell: tuple[int, int]) -> np.ndarray:
    """The cells joined to `cell` through `mask` by edges: every move set's reach (a diagonal or longer move needs
    every cell beside it, so it never joins what edges do not)."""
    from scipy.ndimage import label

    labels, _ = label(mask)
    return labels == labels[cell[1], cell[0]]


def _unreachable(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float,
                 spec: PlannerSpec, depart_s: float) -> PlanningError | Infeasible:
    """Why no way was found, said of the ocean: land, shallows, the move set, or currents on every way."""
    where = f"from cell {start[0]},{start[1]} to cell {goal[0]},{goal[1]}"
    joined = _component(grid.glidable, start)
    if not joined[goal[1], goal[0]]:
        if grid.nogo is not None and _component(grid.deep, start)[goal[1], goal[0]]:
            return Infeasible(f"no path {where}: no-go zones (--avoid) separate them; choose points on the same side")
        if grid.min_depth_m > 0 and _component(grid.water, start)[goal[1], goal[0]]:
            ringed = "goal" if _component(grid.glidable, goal).sum() <= joined.sum() else "start"
            return Infeasible(f"no path {where}: water shallower than {grid.min_depth_m:g} m (bottom clearance + "
                              f"minimum dive, the shallowest water one glide cycle fits in) rings the {ringed}; "
                              f"choose a {ringed} beyond the shallows, or lower --bottom-clearance or --min-dive-depth")
        return PlanningError(f"no path {where}: land separates them; choose a goal in the same body of water")
    if spec.neighbours < 32 or spec.algorithm != "astar":
        wide = astar.search(grid, start, goal, speed, PlannerSpec(neighbours=32), depart_s)
        if wide.cells is not None:
            hours = timed(grid, "astar", wide.cells, speed, 0.0, 0, None, 32, depart_s).travel_time_s / 3600.0
            if spec.algorithm == "levelset":
                return Infeasible(f"no route {where} down the level-set front that can be flown on this grid, but "
                                  f"A* with 32 moves finds a way ({hours:.1f} h); plan with --algorithm astar")
            return Infeasible(f"no feasible path {where} with {spec.neighbours} moves ({spec.algorithm}): the "
                              f"currents are stronger than the vehicle's {speed:g} m/s along each of its "
                              f"{spec.neighbours} headings somewhere on every way, but with 32 moves a way exists "
                              f"({hours:.1f} h); plan with --neighbours 32")
    headings = "any heading" if spec.refine or spec.algorithm == "levelset" else "any of 32 headings"
    return Infeasible(
        f"no feasible path {where}: the currents are stronger than the vehicle's {speed:g} m/s on every way "
        f"through, at {headings}; raise --speed or pick another goal"
    )


def _any_heading(grid: GridMap, found: Search, speed: float, runtime: float, depart_s: float) -> CellPath:
    """A route of any heading (the level-set planner's), timed in the continuous model."""
    from .continuous import field_of, line_times

    px, py = found.line
    times = line_times(*field_of(grid), grid.glidable, px, py, depart_s, speed)
    line = any_heading_line(grid, px, py, times)
    return CellPath(algorithm="levelset", neighbours=8, cells=found.cells, travel_time_s=float(times.sum()),
                    distance_m=float(np.hypot(np.diff(px), np.diff(py)).sum()), runtime_s=runtime,
                    expanded=found.expanded, depart_s=depart_s, graph_time_s=found.front_s, line=line)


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
    if spec.algorithm == "neural":
        neural.check_table(grid, spec.neighbours)
    planner = PLANNERS[spec.algorithm]
    planner.warm_up()
    began = time.perf_counter()
    if coarse.wanted(grid, spec):
        found = coarse.coarse_to_fine(planner.search, grid, start, goal, speed, spec, depart_s)
    else:
        found = planner.search(grid, start, goal, speed, spec, depart_s)
    runtime = time.perf_counter() - began
    if found.cells is None and spec.refine and spec.algorithm in ("astar", "neural"):
        found = levelset.search(grid, start, goal, speed, spec, depart_s)  # a way between the graph's headings
        runtime = time.perf_counter() - began
    if found.cells is None:
        raise _unreachable(grid, start, goal, speed, spec, depart_s)
    if found.line is not None:
        path = _any_heading(grid, found, speed, runtime, depart_s)
    else:
        path = timed(grid, spec.algorithm, found.cells, speed, runtime, found.expanded, found.iterations,
                     spec.neighbours, depart_s)
        path = replace(path, corridor_cells=found.corridor)
    if grid.series is not None and path.feasible and path.line is None:
        from .fifo import check_fifo

        arrive = depart_s + path.travel_time_s
        path = replace(path, fifo=check_fifo(grid, path.cells, speed, spec.neighbours, depart_s, arrive))
    if spec.refine and spec.algorithm != "astar-distance":  # the distance planner is the untimed comparison
        from .refine import refine

        path = refine(grid, path, speed)
    if grid.series is not None:
        grid.series.release()  # the pages the search front read: the later stages read a few of them again
    return path
