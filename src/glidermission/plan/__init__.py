"""Stage 2: the velocity model and the planners."""

from .cellpath import CellPath, step_times
from .planners import ALGORITHMS, PLANNERS, plan_path
from .spec import PlannerSpec

__all__ = ["ALGORITHMS", "PLANNERS", "CellPath", "PlannerSpec", "plan_path", "step_times"]
