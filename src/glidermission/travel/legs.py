"""Legs: the path cut at its inflection points, and the shallowest water under each leg's track."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..ocean.gridmap import GridMap
from ..plan.moves import neighbourhood


@dataclass(frozen=True)
class Legs:
    """Straight stretches of a cell path; ``bounds[i]`` = (first, last) path indices of leg i."""

    bounds: np.ndarray  # (n, 2) int
    shallowest_m: np.ndarray  # μ: shallowest water depth the track passes over or touches


def inflection_indices(cells: np.ndarray) -> np.ndarray:
    """Path indices where the move direction changes, start and goal included."""
    if len(cells) < 2:
        return np.array([0], dtype=np.int64)
    steps = np.diff(cells, axis=0)
    turns = np.flatnonzero(np.any(steps[1:] != steps[:-1], axis=1)) + 1
    return np.concatenate([[0], turns, [len(cells) - 1]]).astype(np.int64)


def touched_cells(cells: np.ndarray, neighbours: int = 8) -> np.ndarray:
    """Cells a straight leg's ground track passes over or touches: every cell each move needs to be water
    (the cells it passes through, and those beside each cell corner it passes exactly through)."""
    moves = neighbourhood(neighbours)
    out = [cells]
    for (x, y), (dx, dy) in zip(cells[:-1], np.diff(cells, axis=0)):
        ox, oy = moves.water_cells(moves.index(int(dx), int(dy)))
        out.append(np.stack([x + ox, y + oy], axis=1))
    return np.concatenate(out)


def cut_legs(grid: GridMap, cells: np.ndarray, neighbours: int = 8) -> Legs:
    """Cut a path at its turns, with the shallowest water under each leg."""
    points = inflection_indices(cells)
    bounds = np.stack([points[:-1], points[1:]], axis=1) if len(points) > 1 else np.zeros((0, 2), np.int64)
    shallowest = np.empty(len(bounds))
    for i, (a, b) in enumerate(bounds):  # one entry per leg
        touched = touched_cells(cells[a:b + 1], neighbours)
        shallowest[i] = grid.depth[touched[:, 1], touched[:, 0]].min()
    return Legs(bounds=bounds, shallowest_m=shallowest)
