"""Legs: the route cut at its turns, and the shallowest water under each stretch of its track."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..ocean.gridmap import GridMap
from ..plan.cellpath import Line
from ..plan.continuous import segment_cells


@dataclass(frozen=True)
class Legs:
    """Straight stretches of a route; ``bounds[i]`` = (first, last) vertex indices of leg i on the route's line."""

    bounds: np.ndarray  # (n, 2) int
    shallowest_m: np.ndarray  # μ: shallowest water depth the track passes over or touches


def segment_depths(grid: GridMap, line: Line) -> np.ndarray:
    """The shallowest water each segment of the line passes over or touches (the cells it passes through, and those
    at each cell corner it passes exactly through: on the move graph, every cell the move needs)."""
    fx = (line.x_m - grid.x[0]) / grid.cell_size_m
    fy = (line.y_m - grid.y[0]) / grid.cell_size_m
    out = np.empty(len(fx) - 1)
    for k in range(len(out)):  # one entry per segment
        cells = segment_cells(grid.rows, grid.cols, fx[k], fy[k], fx[k + 1], fy[k + 1])
        cx = cells[:, 0].clip(0, grid.cols - 1)
        cy = cells[:, 1].clip(0, grid.rows - 1)
        out[k] = grid.depth[cy, cx].min()
    return out


def cut_legs(line: Line, depths: np.ndarray) -> Legs:
    """Cut a route at its turns, with the shallowest water under each leg (`depths`: per segment)."""
    points = line.turns
    bounds = np.stack([points[:-1], points[1:]], axis=1) if len(points) > 1 else np.zeros((0, 2), np.int64)
    shallowest = np.array([depths[a:max(b, a + 1)].min() for a, b in bounds])
    return Legs(bounds=bounds, shallowest_m=shallowest)
