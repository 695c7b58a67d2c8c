"""A route through via points: each stretch planned from the arrival of the one before (so that currents which change
in time are met when they happen) and joined into one CellPath that surfaces at every via point; for an order given,
the whole is optimal when each stretch is (arriving earlier never arrives later: FIFO, plan/fifo.py)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import PlanningError
from ..ocean.gridmap import GridMap
from .cellpath import CellPath, Line, path_distance, route_line
from .planners import plan_path
from .spec import FifoCheck, PlannerSpec
from .zone_files import Zone
from .zones import explained

Cell = tuple[int, int]


@dataclass(frozen=True)
class Stretch:
    """One stretch of the route: where it ends ("via 1" … or "goal"), its cells, and when it departs and arrives,
    in seconds after the mission's departure."""

    to: str
    start: Cell
    end: Cell
    depart_s: float
    travel_time_s: float

    @property
    def arrive_s(self) -> float:
        return self.depart_s + self.travel_time_s


def stop_names(count: int) -> list[str]:
    """The names of the stops after the start: via 1 … via n, goal."""
    return [f"via {i + 1}" for i in range(count - 1)] + ["goal"]


def _where(a: Cell, b: Cell, name: str) -> str:
    return f"from cell {a[0]},{a[1]} to {name} (cell {b[0]},{b[1]})"


def plan_stretch(grid: GridMap, a: Cell, b: Cell, name: str, speed: float, spec: PlannerSpec, depart_s: float,
                 zones: tuple[Zone, ...]) -> CellPath:
    """One stretch, its failure said of the zones where they are why."""
    try:
        return plan_path(grid, a, b, speed, spec, depart_s)
    except PlanningError as exc:
        raise explained(exc, grid, zones, a, b, _where(a, b, name)) from None


def plan_route(grid: GridMap, stops: Sequence[Cell], speed: float, spec: PlannerSpec, depart_s: float = 0.0,
               zones: tuple[Zone, ...] = (), progress: Callable[[str], None] | None = None
               ) -> tuple[CellPath, tuple[Stretch, ...]]:
    """The route from stops[0] through every later stop in order, and its stretches."""
    if len(stops) == 2:
        path = plan_stretch(grid, stops[0], stops[1], "goal", speed, spec, depart_s, zones)
        return path, (Stretch("goal", stops[0], stops[1], 0.0, path.travel_time_s or 0.0),)
    paths, stretches, t = [], [], depart_s
    for k, (a, b, name) in enumerate(zip(stops[:-1], stops[1:], stop_names(len(stops) - 1))):
        if progress:
            progress(f"stretch {k + 1} of {len(stops) - 1}, to {name}")
        if a == b:
            raise PlanningError(f"{name} is in the same cell {b[0]},{b[1]} as the stop before it; give stops in "
                                "different cells")
        path = plan_stretch(grid, a, b, name, speed, spec, t, zones)
        if not path.feasible:
            raise PlanningError(f"{spec.algorithm} finds a path {_where(a, b, name)} that the vehicle cannot fly "
                                "against the currents on it, and a route through via points goes on from where "
                                "each stretch arrives; plan with astar")
        paths.append(path)
        stretches.append(Stretch(name, a, b, t - depart_s, float(path.travel_time_s)))
        t += float(path.travel_time_s)
    return joined(grid, paths, speed), tuple(stretches)


def _fifo(paths: list[CellPath]) -> FifoCheck | None:
    checks = [p.fifo for p in paths if p.fifo is not None]
    if not checks:
        return None
    return FifoCheck(sum(c.moves_checked for c in checks), sum(c.times_checked for c in checks),
                     sum(c.violations for c in checks), max(c.worst_gain_s for c in checks))


def _sum(values: list[float | None]) -> float | None:
    return None if any(v is None for v in values) else float(sum(values))


def joined(grid: GridMap, paths: list[CellPath], speed: float) -> CellPath:
    """Stretches as one path: cells (and the line flown, when any stretch has one) end to end, the junctions
    kept as via points where the vehicle turns and surfaces."""
    cells = np.concatenate([paths[0].cells] + [p.cells[1:] for p in paths[1:]])
    vias = tuple(int(k) for k in np.cumsum([len(p.cells) - 1 for p in paths])[:-1])
    line = None
    if any(p.line is not None for p in paths):
        lines = [route_line(grid, p, speed) for p in paths]
        starts = np.concatenate([[0], np.cumsum([len(seg.x_m) - 1 for seg in lines])])
        turns = np.unique(np.concatenate([seg.turns + s for seg, s in zip(lines, starts)]))
        line = Line(x_m=np.concatenate([lines[0].x_m] + [seg.x_m[1:] for seg in lines[1:]]),
                    y_m=np.concatenate([lines[0].y_m] + [seg.y_m[1:] for seg in lines[1:]]),
                    time_s=np.concatenate([seg.time_s for seg in lines]), turns=turns,
                    vias=tuple(int(s) for s in starts[1:-1]))
    first = paths[0]
    iterations = [p.iterations for p in paths]
    return CellPath(algorithm=first.algorithm, neighbours=first.neighbours, cells=cells,
                    travel_time_s=_sum([p.travel_time_s for p in paths]),
                    distance_m=float(sum(p.distance_m for p in paths)) if line is not None else
                    path_distance(grid, cells), runtime_s=float(sum(p.runtime_s for p in paths)),
                    expanded=int(sum(p.expanded for p in paths)),
                    iterations=None if None in iterations else int(sum(iterations)), depart_s=first.depart_s,
                    fifo=_fifo(paths), graph_time_s=_sum([p.graph_time_s for p in paths]), line=line, vias=vias)
