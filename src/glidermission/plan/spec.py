"""What the planning stage is asked to do: the `[planner]` section of a mission."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PlannerSpec:
    """The algorithm, the move set (8: the paper's model; 16 or 32: the piecewise model; plan/moves.py), whether the
    route is refined to any heading after the search (plan/refine.py), the neural grid's γ and β
    (plan/neural.py) and whether the search goes coarse to fine (plan/coarse.py). As constructed, the paper's
    planner; a mission plans with DEFAULT_PLANNER unless told."""

    algorithm: str = "astar"
    neighbours: int = 8
    refine: bool = False
    neural_gamma: float = 0.0005
    neural_beta: float = 1.0
    neural_schedule: str = "sweep"  # or "paper": the paper's synchronous update (plan/neural.py)
    coarse_to_fine: str = "auto"  # or "on", "off" (plan/coarse.py)


DEFAULT_PLANNER = PlannerSpec(neighbours=32, refine=True)  # what `plan` and a mission file use unless told


@dataclass(frozen=True)
class Search:
    """What a planner found: the cells from start to goal (None: unreachable) and its effort."""

    cells: np.ndarray | None  # (n, 2) int, (x, y) from start to goal
    expanded: int
    iterations: int | None = None
    line: tuple[np.ndarray, np.ndarray] | None = None  # a route of any heading (x, y metres), where one is found
    front_s: float | None = None  # the level-set front's arrival at the goal
    corridor: int | None = None  # coarse-to-fine: the fine cells searched (None: the whole grid)


@dataclass(frozen=True)
class FifoCheck:
    """Where the currents change in time: how many moves and times were checked for FIFO, and what failed."""

    moves_checked: int
    times_checked: int
    violations: int
    worst_gain_s: float  # how much sooner a later departure arrives, at worst (inf: a move opens by waiting)

    @property
    def holds(self) -> bool:
        return self.violations == 0
