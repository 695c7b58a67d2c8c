"""`glidermission experiment paper`: the paper's figures 7, 11, 12 and 13 and its Table 1, on our maps."""

from __future__ import annotations

import os
import platform
import statistics
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..errors import PlanningError
from ..ocean.build import load_environment
from ..ocean.gridmap import GridMap
from ..plan import PlannerSpec, plan_path
from ..plan.moves import NEIGHBOURHOODS
from ..resources import bundled
from ..travel import plan_mission
from ..travel.legs import inflection_indices
from ..usecases.spec import CURRENT_MODES, MissionSpec, load_mission
from .reference import dijkstra_time

TABLE1_MAP = "18x38"
TABLE1_ROUTES = [((0, 0), (19, 16)), ((25, 7), (14, 7)), ((0, 16), (19, 16))]
WAYPOINT_MAP = "71x158"


@dataclass(frozen=True)
class Scenario:
    """One of the paper's maps: its mission settings and its grid (strong mode), read once."""

    name: str
    spec: MissionSpec
    grid: GridMap

    @property
    def speed(self) -> float:
        return self.spec.vehicle.speed_mps

    @property
    def start(self) -> tuple[int, int]:
        return self.spec.route.start.cell

    @property
    def goal(self) -> tuple[int, int]:
        return self.spec.route.goal.cell


def paper_scenarios() -> list[Scenario]:
    found = []
    for entry in sorted(bundled("paper").glob("*.toml")):
        spec = load_mission(entry)
        found.append(Scenario(entry.stem, spec, load_environment(spec.environment, spec.vehicle.speed_mps)))
    return sorted(found, key=lambda sc: sc.grid.rows * sc.grid.cols)


def _plan(grid, start, goal, speed, algorithm: str, neighbours: int = 8):
    return plan_path(grid, start, goal, speed, PlannerSpec(algorithm=algorithm, neighbours=neighbours))


def _timings(grid, start, goal, speed, algorithm: str, repeats: int) -> list[float]:
    return [_plan(grid, start, goal, speed, algorithm).runtime_s for _ in range(repeats)]


def planning_times(scenarios: list[Scenario], repeats: int) -> list[dict[str, Any]]:
    rows = []
    for sc in scenarios:
        name, grid, start, goal, speed = sc.name, sc.grid, sc.start, sc.goal, sc.speed
        astar = _timings(grid, start, goal, speed, "astar", repeats)
        neural = _timings(grid, start, goal, speed, "neural", repeats)
        reference = [dijkstra_time(grid, start, goal, speed)[1] for _ in range(repeats)]
        rows.append({"map": name, "cells": grid.rows * grid.cols,
                     **{f"{label}_median_s": statistics.median(v) for label, v in
                        (("astar", astar), ("neural", neural), ("scipy", reference))},
                     **{f"{label}_min_s": min(v) for label, v in
                        (("astar", astar), ("neural", neural), ("scipy", reference))},
                     **{f"{label}_max_s": max(v) for label, v in
                        (("astar", astar), ("neural", neural), ("scipy", reference))}})
    return rows


def travel_times(scenarios: list[Scenario]) -> list[dict[str, Any]]:
    """Optimal travel time per map and current mode on 8, 16 and 32 moves; both planners and scipy's Dijkstra on
    the same graph must agree on every one (the run stops if they do not)."""
    rows = []
    for sc in scenarios:
        row: dict[str, Any] = {"map": sc.name}
        for mode, ratio in CURRENT_MODES.items():
            grid = sc.grid.with_current_ratio(ratio, sc.speed)
            by_moves: dict[str, float | None] = {}
            for n in NEIGHBOURHOODS:
                try:
                    a = _plan(grid, sc.start, sc.goal, sc.speed, "astar", n).travel_time_s
                    b = _plan(grid, sc.start, sc.goal, sc.speed, "neural", n).travel_time_s
                    best, _ = dijkstra_time(grid, sc.start, sc.goal, sc.speed, n)
                except PlanningError:
                    a = b = best = None
                if a is not None and not (abs(a - b) <= 1e-9 * a and abs(a - best) <= 1e-9 * a):
                    raise AssertionError(f"{sc.name} {mode} {n} moves: astar {a}, neural {b} and Dijkstra {best} "
                                         "disagree")
                by_moves[str(n)] = a
            row[mode] = {"astar_s": by_moves["8"], "neural_s": by_moves["8"], "by_moves": by_moves}
        rows.append(row)
    return rows


def _named(scenarios: list[Scenario], name: str) -> Scenario:
    return next(sc for sc in scenarios if sc.name == name)


def table1(scenarios: list[Scenario]) -> list[dict[str, Any]]:
    sc = _named(scenarios, TABLE1_MAP)
    rows = []
    for start, goal in TABLE1_ROUTES:
        improved = _plan(sc.grid, start, goal, sc.speed, "astar")
        traditional = _plan(sc.grid, start, goal, sc.speed, "astar-distance")
        rows.append({"start": list(start), "goal": list(goal), "improved_s": improved.travel_time_s,
                     "improved_km": improved.distance_m / 1000, "traditional_s": traditional.travel_time_s,
                     "traditional_km": traditional.distance_m / 1000, "traditional_feasible": traditional.feasible,
                     "improved_cells": improved.cells.tolist(), "traditional_cells": traditional.cells.tolist()})
    return rows


def waypoints(scenarios: list[Scenario]):
    sc = _named(scenarios, WAYPOINT_MAP)
    grid = sc.grid
    path = _plan(grid, sc.start, sc.goal, sc.speed, "neural")
    mission = plan_mission(grid, path, sc.spec.vehicle)  # the paper's rule: h/f over the ground
    dives = mission.waypoints.dive_depth_m[:-1]
    result = {"map": WAYPOINT_MAP, "inflection_points": len(inflection_indices(path.cells)),
              "waypoints": len(mission.waypoints), "max_dive_depth_m": float(dives.max()),
              "min_dive_depth_m": float(dives.min()), "travel_time_s": path.travel_time_s,
              "paper": {"inflection_points": 23, "waypoints": 46, "max_dive_depth_m": 848.5281,
                        "min_dive_depth_m": 200.0}}
    return result, grid, mission


def machine() -> dict[str, str]:
    import numba
    import scipy

    return {"python": platform.python_version(), "platform": platform.platform(), "processor": platform.machine(),
            "cpus": str(os.cpu_count()), "glidermission": __version__, "numpy": np.__version__,
            "scipy": scipy.__version__, "numba": numba.__version__}


def run(out: Path, repeats: int = 5, log=print) -> dict[str, Any]:
    from ..files import dumps, write_all
    from . import figures
    from .report import markdown

    scenarios = paper_scenarios()
    log(f"planning times on {len(scenarios)} maps, {repeats} repetitions ...")
    timing = planning_times(scenarios, repeats)
    log("travel times in the strong, middle and weak current modes ...")
    travel = travel_times(scenarios)
    log("traditional vs improved A* (Table 1) ...")
    t1 = table1(scenarios)
    log("waypoints on the 71x158 map ...")
    wp, wp_grid, wp_mission = waypoints(scenarios)
    results = {"machine": machine(), "repeats": repeats, "planning_time": timing, "travel_time": travel,
               "table1": t1, "waypoints": wp}
    table1_grid = _named(scenarios, TABLE1_MAP).grid
    text = markdown(results)
    jobs = [("results.json", lambda p: p.write_text(dumps(results) + "\n", encoding="utf-8")),
            ("report.md", lambda p: p.write_text(text, encoding="utf-8")),
            ("planning_time.png", lambda p: figures.planning_time(timing, p)),
            ("travel_time.png", lambda p: figures.travel_time(travel, p)),
            ("table1_routes.png", lambda p: figures.table1_routes(table1_grid, t1, p)),
            ("sawtooth_71x158.png", lambda p: figures.sawtooth(wp_grid, wp_mission, p))]
    write_all(out, jobs)
    log(text)
    return results
