"""The default plan against the continuous optimum, beyond the paper: the mission time of the glide cycles on the
paper's 8 moves, on 16 and 32, refined, and by the level-set planner, over the exact straight line in uniform
currents and over the level-set route at half the cell size on a meandering jet and a double gyre."""

from __future__ import annotations

import math

import numpy as np

from ..errors import PlanningError
from ..ocean.gridmap import GridMap
from ..plan import PlannerSpec, plan_path
from ..plan.spec import DEFAULT_PLANNER
from ..travel import GlideSettings, plan_mission
from .results import OptimumRow

VG = 0.3
N = 61  # cells a side, 1 km each
SPECS = (PlannerSpec(neighbours=8), PlannerSpec(neighbours=16), PlannerSpec(neighbours=32), DEFAULT_PLANNER,
         PlannerSpec(algorithm="levelset"))


def _grid(u: np.ndarray, v: np.ndarray, cell: float) -> GridMap:
    n = u.shape[0]
    return GridMap(x=np.arange(n) * cell, y=np.arange(n) * cell, u=u, v=v, depth=np.full(u.shape, 4000.0),
                   cell_size_m=cell)


def _km(n: int, cell: float) -> tuple[np.ndarray, np.ndarray]:
    yy, xx = np.mgrid[0:n, 0:n] * (cell / 1000.0)
    return xx, yy


def jet(n: int, cell: float) -> GridMap:
    """A meandering jet eastward across the middle, divergence-free (ψ = −U·L·tanh(η)), max |c| = 1.5·Vg."""
    xx, yy = _km(n, cell)
    amp, k = 6.0, 2 * math.pi / 40.0
    eta = (yy - 30.0 - amp * np.sin(k * xx)) / 8.0
    u, v = 1.0 / np.cosh(eta) ** 2, amp * k * np.cos(k * xx) / np.cosh(eta) ** 2
    scale = 1.5 * VG / np.hypot(u, v).max()
    return _grid(u * scale, v * scale, cell)


def gyre(n: int, cell: float) -> GridMap:
    """The static double gyre, ψ = sin(πx)·sin(πy) on [0, 2] × [0, 1] stretched to the grid, max |c| = 1.5·Vg."""
    xx, yy = _km(n, cell)
    x, y = 2.0 * xx / 60.0, yy / 60.0
    u, v = -np.pi * np.sin(np.pi * x) * np.cos(np.pi * y), np.pi * np.cos(np.pi * x) * np.sin(np.pi * y)
    scale = 1.5 * VG / np.hypot(u, v).max()
    return _grid(u * scale, v * scale, cell)


def straight_line(c: tuple[float, float], d: np.ndarray) -> float:
    """T = D / (c·ê + √(Vg² − (c×ê)²)): the optimum in a uniform current."""
    distance = float(np.hypot(*d))
    ex, ey = d / distance
    cross = c[0] * ey - c[1] * ex
    return distance / (c[0] * ex + c[1] * ey + math.sqrt(VG * VG - cross * cross))


def _row(name: str, reference: str, grid: GridMap, start, goal, best: float) -> OptimumRow:
    glide = GlideSettings(speed_mps=VG)
    times = []
    for spec in SPECS:
        try:
            times.append(plan_mission(grid, plan_path(grid, start, goal, VG, spec), glide).travel_time_s)
        except PlanningError:
            times.append(None)
    return OptimumRow(name, reference, best, *times)


def continuous_optimum() -> tuple[OptimumRow, ...]:
    """The rows of the table: three uniform currents and still water, the jet and the gyre."""
    rows = []
    start = (30, 30)
    for ratio, toward, route in ((0.0, 0.0, 21.8), (0.5, 10.0, 17.0), (1.2, 30.0, 37.0), (1.5, 30.0, 37.0)):
        c = (ratio * VG * math.cos(math.radians(toward)), ratio * VG * math.sin(math.radians(toward)))
        goal = (start[0] + round(26 * math.cos(math.radians(route))),
                start[1] + round(26 * math.sin(math.radians(route))))
        grid = _grid(np.full((N, N), c[0]), np.full((N, N), c[1]), 1000.0)
        name = "still water" if ratio == 0 else f"uniform {ratio:g}·Vg toward {toward:g}°"
        rows.append(_row(f"{name}, route {route:g}°", "exact straight line", grid, start, goal,
                         straight_line(c, np.subtract(goal, start) * 1000.0)))
    for field, name, start, goal in ((jet, "meandering jet 1.5·Vg, across", (30, 4), (34, 56)),
                                     (gyre, "double gyre 1.5·Vg", (8, 8), (52, 50))):
        fine = plan_path(field(2 * N - 1, 500.0), (2 * start[0], 2 * start[1]), (2 * goal[0], 2 * goal[1]), VG,
                         PlannerSpec(algorithm="levelset")).travel_time_s
        rows.append(_row(name, "level set at 500 m", field(N, 1000.0), start, goal, fine))
    return tuple(rows)
