"""The fastest order over via points (`--via-order best`), start and goal fixed: every stretch between two stops
planned with the mission's own planner, then the order minimising their sum — every order tried up to EXACT_UP_TO
via points, beyond that nearest neighbour improved by 2-opt (a heuristic; the README says so).

Each stretch is timed departing at the mission's departure: in steady currents that is its time whenever it is
flown, so the order is the exact best; in currents that change in time the order is chosen on those times and the
route is then planned through the currents as they come (stated, not claimed exact)."""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence

import numpy as np

from ..errors import Infeasible, PlanningError
from ..ocean.gridmap import GridMap
from .planners import plan_path
from .spec import PlannerSpec

EXACT_UP_TO = 8
MAX_ORDERED = 20  # every stretch between two of them is planned: 20 via points are 420 plans
Cell = tuple[int, int]


def stretch_times(grid: GridMap, stops: Sequence[Cell], speed: float, spec: PlannerSpec, depart_s: float,
                  progress: Callable[[str], None] | None = None) -> np.ndarray:
    """T[i, j]: the planned time from stop i to stop j (inf where no way can be flown); the start is row 0, the goal
    the last column, and nothing leads back to the start or out of the goal."""
    n = len(stops)
    times = np.full((n, n), np.inf)
    pairs = [(i, j) for i in range(n - 1) for j in range(1, n) if i != j and not (i == 0 and j == n - 1 and n > 2)]
    for k, (i, j) in enumerate(pairs):
        if progress and k % 8 == 0:
            progress(f"ordering the via points: stretch {k + 1} of {len(pairs)}")
        try:
            path = plan_path(grid, stops[i], stops[j], speed, spec, depart_s)
        except PlanningError:
            continue
        if path.feasible:
            times[i, j] = path.travel_time_s
    return times


def _cost(times: np.ndarray, order: Sequence[int]) -> float:
    seq = [0, *order, len(times) - 1]
    return float(sum(times[a, b] for a, b in zip(seq[:-1], seq[1:])))


def _exact(times: np.ndarray, vias: int) -> tuple[int, ...]:
    best, best_cost = tuple(range(1, vias + 1)), np.inf
    for order in itertools.permutations(range(1, vias + 1)):
        cost = _cost(times, order)
        if cost < best_cost:
            best, best_cost = order, cost
    return best


def _heuristic(times: np.ndarray, vias: int) -> tuple[int, ...]:
    left, order, here = set(range(1, vias + 1)), [], 0
    while left:
        here = min(left, key=lambda j: times[here, j])
        order.append(here)
        left.remove(here)
    improved = True
    while improved:
        improved = False
        for a in range(len(order) - 1):
            for b in range(a + 1, len(order)):
                trial = order[:a] + order[a:b + 1][::-1] + order[b + 1:]
                if _cost(times, trial) < _cost(times, order) - 1e-9:
                    order, improved = trial, True
    return tuple(order)


def best_order(times: np.ndarray) -> tuple[int, ...]:
    """The via points' order (indices 1..n of the stops) of least total time; Infeasible when none can be flown."""
    vias = len(times) - 2
    order = _exact(times, vias) if vias <= EXACT_UP_TO else _heuristic(times, vias)
    if not np.isfinite(_cost(times, order)):
        raise Infeasible("no order of the via points can be flown: the currents are stronger than the vehicle on "
                         "a stretch every order needs; drop a via point or plan with --via-order as-given to see "
                         "which stretch fails")
    return order
