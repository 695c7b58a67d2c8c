"""Choose a planner, check the request, time the search and return a CellPath."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..errors import OptionError, PlanningError
from ..ocean.gridmap import GridMap
from .astar import astar_kernel, walk_parents
from .cellpath import CellPath, timed
from .neural import edge_times, follow_stimulus, neural_kernel

ALGORITHMS = ("astar", "neural", "astar-distance")


@dataclass(frozen=True)
class NeuralParams:
    """The paper's neural-grid parameters (its defaults: β = 1, γ = 0.0005, v = 200, r = 2)."""

    beta: float = 1.0
    gamma: float = 0.0005
    v: float = 200.0
    r: float = 2.0
    max_sweeps: int = 100_000

    def check(self) -> None:
        if not (0.0 < self.beta <= 1.0):
            raise OptionError(f"--neural-beta must be in (0, 1] so that activity stays in [0, 1]; got {self.beta}")
        if not (self.gamma > 0.0 and math.isfinite(self.gamma)):
            raise OptionError(f"--neural-gamma must be a positive number; got {self.gamma}")
        if not self.v >= 1.0:
            raise OptionError(f"--neural-v must be at least 1 (the paper takes v >> 1); got {self.v}")
        if not (math.sqrt(2.0) < self.r <= 2.0):
            raise OptionError(
                f"--neural-r must be in (√2, 2] (the eight neighbours of the edge model); got {self.r}"
            )

    @property
    def kappa(self) -> float:
        """Per-hop shift of the log-activity (seconds) that β < 1 adds."""
        return -math.log(self.beta) / self.gamma


def check_cell(grid: GridMap, cell: tuple[int, int], what: str) -> None:
    x, y = cell
    if not (0 <= x < grid.cols and 0 <= y < grid.rows):
        raise PlanningError(
            f"{what} cell {x},{y} is outside the grid (columns 0..{grid.cols - 1}, rows 0..{grid.rows - 1})"
        )
    if not grid.water[y, x]:
        raise PlanningError(f"{what} cell {x},{y} is on land (depth {grid.depth[y, x]:g} m); choose a water cell")


def _warm_up() -> None:
    """Load the compiled kernels once so that planner timings exclude compilation."""
    z = np.zeros((2, 2))
    w = np.ones((2, 2), dtype=np.bool_)
    astar_kernel(z, z, w, 0, 3, 1.0, 1.0, True, 1.0)
    walk_parents(np.array([-1, 0, 0, 0]), 0, 3)
    _, stim, _, _ = neural_kernel(edge_times(z, z, w, 1.0, 1.0), 1, 1, 0.0, 10)
    follow_stimulus(stim, 0, 0, 1, 1)


def _astar(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float,
           by_time: bool) -> tuple[np.ndarray | None, int]:
    water = grid.water
    nx = grid.cols
    s = start[1] * nx + start[0]
    g = goal[1] * nx + goal[0]
    # the heuristic: distance at the best speed any move can have (time), or distance itself
    h_scale = grid.cell_size_m / (grid.max_current() + speed) if by_time else grid.cell_size_m
    u = np.nan_to_num(grid.u)
    v = np.nan_to_num(grid.v)
    parent, expanded = astar_kernel(u, v, water, s, g, speed, grid.cell_size_m, by_time, h_scale)
    if s != g and parent[g] < 0:
        return None, expanded
    chain = walk_parents(parent, s, g)
    return np.stack([chain % nx, chain // nx], axis=1), expanded


def _neural(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float,
            params: NeuralParams) -> tuple[np.ndarray | None, int, int]:
    t = edge_times(np.nan_to_num(grid.u), np.nan_to_num(grid.v), grid.water, speed, grid.cell_size_m)
    tau, stim, sweeps, updates = neural_kernel(t, goal[0], goal[1], params.kappa, params.max_sweeps)
    if not np.isfinite(tau[start[1], start[0]]):
        return None, updates, sweeps
    return follow_stimulus(stim, start[0], start[1], goal[0], goal[1]), updates, sweeps


def _unreachable(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float,
                 algorithm: str) -> PlanningError:
    land_only, _ = _astar(grid, start, goal, speed, by_time=False)
    where = f"from cell {start[0]},{start[1]} to cell {goal[0]},{goal[1]}"
    if land_only is None:
        return PlanningError(f"no path {where}: land separates them; choose a goal in the same body of water")
    return PlanningError(
        f"no feasible path {where} with {algorithm}: the currents are stronger than the vehicle's "
        f"{speed:g} m/s on every way through; raise --speed or pick another goal"
    )


def plan_path(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float,
              algorithm: str = "astar", neural: NeuralParams | None = None) -> CellPath:
    """Plan from start to goal; raise PlanningError when no path exists, saying why."""
    if algorithm not in ALGORITHMS:
        raise OptionError(f"unknown algorithm '{algorithm}'; choose one of {', '.join(ALGORITHMS)}")
    if not (speed > 0.0 and math.isfinite(speed)):
        raise OptionError(f"--speed must be a positive number of m/s; got {speed}")
    neural = neural or NeuralParams()
    neural.check()
    check_cell(grid, start, "start")
    check_cell(grid, goal, "goal")
    _warm_up()
    iterations = None
    began = time.perf_counter()
    if algorithm == "neural":
        cells, expanded, iterations = _neural(grid, start, goal, speed, neural)
    else:
        cells, expanded = _astar(grid, start, goal, speed, by_time=algorithm == "astar")
    runtime = time.perf_counter() - began
    if cells is None:
        raise _unreachable(grid, start, goal, speed, algorithm)
    return timed(grid, algorithm, cells, speed, runtime, expanded, iterations)
