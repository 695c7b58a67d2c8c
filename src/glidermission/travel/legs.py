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


def densified(line: Line, cell: float) -> Line:
    """The line in pieces of at most a cell, each timed as its share of its segment: the seabed under a long
    segment of a refined route is then told piece by piece, not by its shallowest cell."""
    pieces = np.maximum(1, np.ceil(np.hypot(np.diff(line.x_m), np.diff(line.y_m)) / cell - 1e-9)).astype(np.int64)
    at = np.concatenate([[0], np.cumsum(pieces)])
    s = np.concatenate([np.repeat(np.arange(len(pieces)), pieces) + (np.arange(at[-1]) - np.repeat(at[:-1], pieces))
                        / np.repeat(pieces, pieces), [len(pieces)]])
    k = np.minimum(s.astype(np.int64), len(pieces) - 1)
    frac = s - k
    x = line.x_m[k] + frac * (line.x_m[k + 1] - line.x_m[k])
    y = line.y_m[k] + frac * (line.y_m[k + 1] - line.y_m[k])
    x[-1], y[-1] = line.x_m[-1], line.y_m[-1]
    return Line(x_m=x, y_m=y, time_s=np.repeat(line.time_s / pieces, pieces), turns=at[line.turns],
                vias=tuple(int(at[k]) for k in line.vias))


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
