"""The neural activity grid of the paper (section 3.1.4), in a form that cannot underflow.

The paper's neuron i has activity x_i = g(max_j w_ij·x_j + I_i) with w_ij = exp(−γ·t_ij), t_ij the
travel time of the move i → j, I = +v at the goal and −v at obstacles, and g(a) = 1 for a ≥ 1,
β·a for 0 < a < 1, 0 otherwise. For any v ≥ 1 the goal is pinned at 1 and obstacles at 0, so v changes
nothing and is not an option; the paper's neighbourhood radius r is the move set, `--neighbours` 8, 16 or 32.

Write x_i = exp(−γ·τ_i). Because exp is monotone, max_j exp(−γ t_ij)·exp(−γ τ_j) is
exp(−γ · min_j (t_ij + τ_j)), and β·a becomes a shift of −ln(β)/γ. So the update is exactly

    τ_goal = 0,  τ_obstacle = ∞,  τ_i = min_j (t_ij + τ_j) + κ  with  κ = −ln(β)/γ  (≥ 0 for β ≤ 1),

with the same stimulating neuron argmax_j w_ij·x_j = argmin_j (t_ij + τ_j), the same fixed point and
the same path; x_i = 0 corresponds to τ_i = ∞. τ is in seconds and stays finite where the literal
activity would underflow double precision (exp(−γ·T) < 1e-308 once γ·T > 708, i.e. T > 16 days for
γ = 0.0005). With β = 1, τ_i is the optimal travel time from i to the goal.

Two schedules reach the same fixed point. `sweep` (the default) propagates activity by Gauss-Seidel
sweeps whose direction alternates over the four diagonal orders; only neurons with a neighbour that
changed are updated, and the run ends when a sweep changes no neuron (5-12 sweeps on the paper's maps).
`paper` is the paper's model as written: every iteration updates every neuron from the activities of
the previous iteration (a synchronous, Jacobi update), so activity spreads one move per iteration and
the run takes about as many iterations as the longest chain of moves to the goal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import OptionError
from ..ocean.gridmap import GridMap
from .moves import Moves, neighbourhood
from .spec import PlannerSpec, Search
from .velocity import move_allowed, move_time

SCHEDULES = ("sweep", "paper")


@dataclass(frozen=True)
class NeuralParams:
    """The paper's γ (weights exp(−γ·t)) and β (slope of g); its defaults γ = 0.0005, β = 1."""

    beta: float = 1.0
    gamma: float = 0.0005
    schedule: str = "sweep"
    max_sweeps: int = 100_000

    @staticmethod
    def of(spec: PlannerSpec) -> NeuralParams:
        params = NeuralParams(beta=spec.neural_beta, gamma=spec.neural_gamma, schedule=spec.neural_schedule)
        params.check()
        return params

    def check(self) -> None:
        if not (0.0 < self.beta <= 1.0):
            raise OptionError(f"--neural-beta must be in (0, 1] so that activity stays in [0, 1]; got {self.beta}")
        if not (self.gamma > 0.0 and math.isfinite(self.gamma)):
            raise OptionError(f"--neural-gamma must be a positive number; got {self.gamma}")
        if self.schedule not in SCHEDULES:
            raise OptionError(f"--neural-schedule must be {' or '.join(SCHEDULES)}; got '{self.schedule}'")

    @property
    def kappa(self) -> float:
        """Per-hop shift of the log-activity (seconds) that β < 1 adds."""
        return -math.log(self.beta) / self.gamma


@njit(cache=True)
def edge_times(u: np.ndarray, v: np.ndarray, water: np.ndarray, first: int, count: int, vg: float,
               cell: float) -> np.ndarray:
    """t[k, y, x]: time of move k (table row first + k) out of cell (x, y); -1 where the move is not possible."""
    ny, nx = water.shape
    out = np.full((count, ny, nx), -1.0)
    for y in range(ny):
        for x in range(nx):
            if not water[y, x]:
                continue
            for k in range(count):
                if move_allowed(water, x, y, first + k):
                    out[k, y, x] = move_time(u, v, x, y, first + k, vg, cell)
    return out


@njit(cache=True)
def _mark_sources(t: np.ndarray, dirty: np.ndarray, x: int, y: int, mdx: np.ndarray, mdy: np.ndarray) -> None:
    """Flag the neurons that a change at (x, y) can stimulate: those with a move into it."""
    ny, nx = dirty.shape
    for k in range(mdx.size):
        sx = x - mdx[k]
        sy = y - mdy[k]
        if 0 <= sx < nx and 0 <= sy < ny and t[k, sy, sx] >= 0.0:
            dirty[sy, sx] = True


@njit(cache=True)
def _strongest(t: np.ndarray, tau: np.ndarray, x: int, y: int, mdx: np.ndarray,
               mdy: np.ndarray) -> tuple[float, int]:
    """The neuron's stimulating neighbour under activities `tau`: (min_j t_ij + τ_j, the move j; -1: none)."""
    best = np.inf
    best_k = -1
    for k in range(t.shape[0]):
        step = t[k, y, x]
        if step < 0.0:
            continue
        c = step + tau[y + mdy[k], x + mdx[k]]
        if c < best:
            best = c
            best_k = k
    return best, best_k


@njit(cache=True)
def neural_kernel(t: np.ndarray, goal_x: int, goal_y: int, kappa: float, max_sweeps: int, mdx: np.ndarray,
                  mdy: np.ndarray) -> tuple[np.ndarray, np.ndarray, int, int]:
    """Propagate activity (as τ) from the goal; return τ, the stimulating move, sweeps, updates."""
    _, ny, nx = t.shape
    tau = np.full((ny, nx), np.inf)
    stim = np.full((ny, nx), -1, dtype=np.int8)
    dirty = np.zeros((ny, nx), dtype=np.bool_)
    tau[goal_y, goal_x] = 0.0
    _mark_sources(t, dirty, goal_x, goal_y, mdx, mdy)
    sweeps = 0
    updates = 0
    while sweeps < max_sweeps:
        changed = 0
        flip_y = (sweeps & 1) == 1
        flip_x = (sweeps & 2) == 2
        for yi in range(ny):
            y = ny - 1 - yi if flip_y else yi
            for xi in range(nx):
                x = nx - 1 - xi if flip_x else xi
                if not dirty[y, x]:
                    continue
                dirty[y, x] = False
                if x == goal_x and y == goal_y:
                    continue
                updates += 1
                best, best_k = _strongest(t, tau, x, y, mdx, mdy)
                if best_k >= 0 and best + kappa < tau[y, x]:
                    tau[y, x] = best + kappa
                    stim[y, x] = best_k
                    changed += 1
                    _mark_sources(t, dirty, x, y, mdx, mdy)
        sweeps += 1
        if changed == 0:
            break
    return tau, stim, sweeps, updates


@njit(cache=True)
def synchronous_kernel(t: np.ndarray, goal_x: int, goal_y: int, kappa: float, max_iterations: int,
                       mdx: np.ndarray, mdy: np.ndarray) -> tuple[np.ndarray, np.ndarray, int, int]:
    """The paper's update: all neurons at once from the previous iteration's activities, until none changes."""
    _, ny, nx = t.shape
    tau = np.full((ny, nx), np.inf)
    stim = np.full((ny, nx), -1, dtype=np.int8)
    tau[goal_y, goal_x] = 0.0
    iterations = 0
    updates = 0
    while iterations < max_iterations:
        previous = tau.copy()
        changed = 0
        for y in range(ny):
            for x in range(nx):
                if x == goal_x and y == goal_y:
                    continue
                updates += 1
                best, best_k = _strongest(t, previous, x, y, mdx, mdy)
                if best_k >= 0 and best + kappa < tau[y, x]:
                    tau[y, x] = best + kappa
                    stim[y, x] = best_k
                    changed += 1
        iterations += 1
        if changed == 0:
            break
    return tau, stim, iterations, updates


@njit(cache=True)
def follow_stimulus(stim: np.ndarray, start_x: int, start_y: int, goal_x: int, goal_y: int, mdx: np.ndarray,
                    mdy: np.ndarray) -> np.ndarray:
    """Cells from start to goal following each neuron's stimulating neighbour."""
    ny, nx = stim.shape
    out = np.empty((nx * ny, 2), dtype=np.int64)
    x, y = start_x, start_y
    n = 0
    while True:
        out[n, 0] = x
        out[n, 1] = y
        n += 1
        if (x == goal_x and y == goal_y) or n == nx * ny:
            break
        k = stim[y, x]
        x += mdx[k]
        y += mdy[k]
    return out[:n].copy()


def move_times(grid: GridMap, moves: Moves, speed: float) -> np.ndarray:
    """edge_times of the grid's own currents: read as kept (no NaN-free copy), as only glidable cells, whose
    currents are finite, are ever read."""
    return edge_times(grid.u, grid.v, grid.glidable, moves.first, moves.count, speed, grid.cell_size_m)


def warm_up() -> None:
    """Load the compiled kernels once so that planner timings exclude loading them."""
    z = np.zeros((2, 2), dtype=np.float32)
    m = neighbourhood(8)
    t = edge_times(z, z, np.ones((2, 2), dtype=np.bool_), m.first, m.count, 1.0, 1.0)
    _, stim, _, _ = neural_kernel(t, 1, 1, 0.0, 10, m.dx, m.dy)
    synchronous_kernel(t, 1, 1, 0.0, 10, m.dx, m.dy)
    follow_stimulus(stim, 0, 0, 1, 1, m.dx, m.dy)


def check_table(grid: GridMap, neighbours: int) -> None:
    """Refuse a table of move times (8 bytes a move a cell) larger than the memory free: A* needs none."""
    from ..ocean.memory import available_bytes, human

    moves, cells = neighbourhood(neighbours).count, grid.rows * grid.cols
    need, have = 8 * moves * cells, available_bytes()
    if have is not None and need > have:
        raise OptionError(f"the neural grid's table of {moves} move times a cell needs {human(need)} for {cells:,} "
                          f"cells, more than the {human(have)} this machine has free; plan with --algorithm astar "
                          "(the same optimum) or fewer --neighbours")


def search(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], speed: float, spec: PlannerSpec,
           depart_s: float = 0.0) -> Search:
    """The planner's search from start to goal: the cells and its effort."""
    if grid.series is not None:
        raise OptionError("the neural grid is the paper's static model and cannot plan through currents that change "
                          "in time; use --algorithm astar with --time-varying")
    params = NeuralParams.of(spec)
    m = neighbourhood(spec.neighbours)
    t = move_times(grid, m, speed)
    kernel = synchronous_kernel if params.schedule == "paper" else neural_kernel
    tau, stim, sweeps, updates = kernel(t, goal[0], goal[1], params.kappa, params.max_sweeps, m.dx, m.dy)
    if not np.isfinite(tau[start[1], start[0]]):
        return Search(None, int(updates), int(sweeps))
    return Search(follow_stimulus(stim, start[0], start[1], goal[0], goal[1], m.dx, m.dy), int(updates), int(sweeps))
