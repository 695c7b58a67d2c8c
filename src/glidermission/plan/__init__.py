"""Stage 2: the velocity model and the planners."""

from .cellpath import CellPath, step_times
from .planner import ALGORITHMS, NeuralParams, plan_path

__all__ = ["ALGORITHMS", "CellPath", "NeuralParams", "plan_path", "step_times"]
