"""CellPath: what every planner returns, timed under the same edge model."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..ocean.gridmap import GridMap
from .moves import neighbourhood
from .spec import FifoCheck
from .velocity import path_step_times

TURN_DEG = 15.0  # a line of any heading turns (the vehicle surfaces) where it has bent this much since the last


@dataclass(frozen=True)
class Line:
    """The route as it is flown: vertices in metres (start and goal are cell centres), each segment's time, and the
    vertices where the vehicle turns (start and goal included): every change of move on the graph's route, the sharp
    bends of a refined one, every via point (`vias`, vertices where it must also surface)."""

    x_m: np.ndarray
    y_m: np.ndarray
    time_s: np.ndarray
    turns: np.ndarray
    vias: tuple[int, ...] = ()


@dataclass(frozen=True)
class CellPath:
    """A path of grid cells from start to goal and what it costs under the velocity model.

    ``travel_time_s`` is the route's time (the refined line's when refined, else ``graph_time_s``, the cells' under
    the edge model); None when some step cannot be travelled (``infeasible_step`` then names it).
    """

    algorithm: str
    neighbours: int  # the move set it was planned and is timed on
    cells: np.ndarray  # (n, 2) int, (x, y) from start to goal
    travel_time_s: float | None
    distance_m: float
    runtime_s: float
    expanded: int
    iterations: int | None = None
    infeasible_step: int | None = None
    depart_s: float = 0.0  # departure, seconds after the first snapshot of time-varying currents
    fifo: FifoCheck | None = None  # where the currents change in time
    graph_time_s: float | None = None  # the cells' time under the edge model
    line: Line | None = None  # the refined route; None: the cells' centres are the route
    vias: tuple[int, ...] = ()  # indices of `cells` the route must pass (plan/route.py), start and goal not counted
    corridor_cells: int | None = None  # coarse-to-fine: the fine cells searched (plan/coarse.py); None: all

    @property
    def feasible(self) -> bool:
        return self.travel_time_s is not None


def currents(grid: GridMap) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """(u[time, y, x], v[time, y, x], scale, times_s): the snapshots the planners read (m/s = value × scale),
    one when the field is static (float m/s, scale 1).

    Only water cells are ever read (every cell a move needs is checked first), so land's fill stays as it is.
    """
    s = grid.series
    if s is not None:
        return s.u, s.v, float(s.scale), np.asarray(s.times_s, dtype=np.float64)
    return grid.u[None], grid.v[None], 1.0, np.zeros(1)


def step_times(grid: GridMap, cells: np.ndarray, speed: float, neighbours: int = 8, depart_s: float = 0.0
               ) -> np.ndarray:
    """Time of each step of a cell path, each flown with the currents of its departure (NaN where a step cannot
    be travelled)."""
    moves = neighbourhood(neighbours)
    us, vs, scale, times = currents(grid)
    return path_step_times(us, vs, scale, times, depart_s, grid.glidable, np.ascontiguousarray(cells, dtype=np.int64),
                           moves.first, moves.count, speed, grid.cell_size_m)


def path_distance(grid: GridMap, cells: np.ndarray) -> float:
    """The length of a cell path over the ground, in metres."""
    d = np.diff(cells, axis=0)
    return float(grid.cell_size_m * np.hypot(d[:, 0], d[:, 1]).sum())


def timed(grid: GridMap, algorithm: str, cells: np.ndarray, speed: float, runtime: float, expanded: int,
          iterations: int | None = None, neighbours: int = 8, depart_s: float = 0.0) -> CellPath:
    """Time a planned path under the velocity model, noting the first step that cannot be travelled."""
    times = step_times(grid, cells, speed, neighbours, depart_s)
    bad = np.flatnonzero(~np.isfinite(times))
    total = None if bad.size else float(times.sum())
    return CellPath(algorithm=algorithm, neighbours=neighbours, cells=cells, travel_time_s=total, graph_time_s=total,
                    distance_m=path_distance(grid, cells), runtime_s=runtime, expanded=expanded, iterations=iterations,
                    infeasible_step=int(bad[0]) if bad.size else None, depart_s=depart_s)


def inflection_indices(cells: np.ndarray) -> np.ndarray:
    """Path indices where the move direction changes, start and goal included."""
    if len(cells) < 2:
        return np.array([0], dtype=np.int64)
    steps = np.diff(cells, axis=0)
    turns = np.flatnonzero(np.any(steps[1:] != steps[:-1], axis=1)) + 1
    return np.concatenate([[0], turns, [len(cells) - 1]]).astype(np.int64)


def route_line(grid: GridMap, path: CellPath, speed: float) -> Line:
    """The line the vehicle follows at `speed`: the refined one, or the cell centres timed under the edge model,
    turning at every change of move."""
    if path.line is not None:
        return path.line
    cells = np.asarray(path.cells, dtype=np.int64)
    turns = np.union1d(inflection_indices(cells), np.asarray(path.vias, dtype=np.int64))
    return Line(x_m=grid.x[cells[:, 0]], y_m=grid.y[cells[:, 1]],
                time_s=step_times(grid, cells, speed, path.neighbours, path.depart_s), turns=turns, vias=path.vias)


def any_heading_line(grid: GridMap, px: np.ndarray, py: np.ndarray, times: np.ndarray) -> Line:
    """A line of any heading (refined, or the level-set planner's) with its turns."""
    return Line(x_m=px, y_m=py, time_s=times, turns=sharp_bends(px, py, grid.cell_size_m))


def sharp_bends(px: np.ndarray, py: np.ndarray, spacing: float) -> np.ndarray:
    """The vertices where the line has bent by more than TURN_DEG since the last turn (so that between turns it
    runs within TURN_DEG of straight, and a glide cycle's chord stays near it), start and goal included; none
    closer than `spacing` along the line to the last or to the goal (a waypoint that close is passed on arrival)."""
    course = np.arctan2(np.diff(py), np.diff(px))
    along = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(px), np.diff(py)))])
    turns, heading = [0], course[0] if len(course) else 0.0
    for k in range(1, len(px) - 1):
        bent = abs((course[k] - heading + math.pi) % (2 * math.pi) - math.pi)
        if bent > math.radians(TURN_DEG) and along[k] - along[turns[-1]] >= spacing and along[-1] - along[k] >= spacing:
            turns.append(k)
            heading = course[k]
    return np.array(turns + [len(px) - 1], dtype=np.int64)
