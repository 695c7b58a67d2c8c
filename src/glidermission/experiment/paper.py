"""`glidermission experiment paper`: the paper's figures 7, 11, 12 and 13 and its Table 1, on our maps."""

from __future__ import annotations

import os
import platform
import statistics
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..errors import PlanningError
from ..ocean.gridmap import GridMap
from ..pipeline import load_environment
from ..plan import plan_path
from ..settings import CURRENT_MODES, Settings, load_mission
from ..travel import GlideSettings, plan_mission
from ..travel.legs import inflection_indices
from .reference import dijkstra_time

TABLE1_MAP = "18x38"
TABLE1_ROUTES = [((0, 0), (19, 16)), ((25, 7), (14, 7)), ((0, 16), (19, 16))]
WAYPOINT_MAP = "71x158"


@dataclass(frozen=True)
class Scenario:
    """One of the paper's maps: its mission settings and its grid (strong mode), read once."""

    name: str
    settings: Settings
    grid: GridMap


def paper_scenarios() -> list[Scenario]:
    folder = resources.files("glidermission").joinpath("missions/paper")
    found = []
    for entry in folder.iterdir():
        if entry.name.endswith(".toml"):
            settings = load_mission(Path(str(entry)))
            found.append(Scenario(entry.name[:-5], settings, load_environment(settings)))
    return sorted(found, key=lambda sc: sc.grid.rows * sc.grid.cols)


def _timings(grid, start, goal, speed, algorithm: str, repeats: int) -> list[float]:
    return [plan_path(grid, start, goal, speed, algorithm).runtime_s for _ in range(repeats)]


def planning_times(scenarios: list[Scenario], repeats: int) -> list[dict[str, Any]]:
    rows = []
    for sc in scenarios:
        name, s, grid = sc.name, sc.settings, sc.grid
        start, goal = s.start.cell, s.goal.cell
        astar = _timings(grid, start, goal, s.speed_mps, "astar", repeats)
        neural = _timings(grid, start, goal, s.speed_mps, "neural", repeats)
        reference = [dijkstra_time(grid, start, goal, s.speed_mps)[1] for _ in range(repeats)]
        rows.append({"map": name, "cells": grid.rows * grid.cols,
                     **{f"{label}_median_s": statistics.median(v) for label, v in
                        (("astar", astar), ("neural", neural), ("scipy", reference))},
                     **{f"{label}_min_s": min(v) for label, v in
                        (("astar", astar), ("neural", neural), ("scipy", reference))},
                     **{f"{label}_max_s": max(v) for label, v in
                        (("astar", astar), ("neural", neural), ("scipy", reference))}})
    return rows


def travel_times(scenarios: list[Scenario]) -> list[dict[str, Any]]:
    rows = []
    for sc in scenarios:
        name, s = sc.name, sc.settings
        row: dict[str, Any] = {"map": name}
        for mode, ratio in CURRENT_MODES.items():
            grid = sc.grid.with_current_ratio(ratio, s.speed_mps)
            try:
                a = plan_path(grid, s.start.cell, s.goal.cell, s.speed_mps, "astar").travel_time_s
                n = plan_path(grid, s.start.cell, s.goal.cell, s.speed_mps, "neural").travel_time_s
                best, _ = dijkstra_time(grid, s.start.cell, s.goal.cell, s.speed_mps)
            except PlanningError:
                a = n = best = None
            if a is not None and not (abs(a - n) <= 1e-9 * a and abs(a - best) <= 1e-9 * a):
                raise AssertionError(f"{name} {mode}: astar {a}, neural {n} and Dijkstra {best} disagree")
            row[mode] = {"astar_s": a, "neural_s": n}
        rows.append(row)
    return rows


def _named(scenarios: list[Scenario], name: str) -> Scenario:
    return next(sc for sc in scenarios if sc.name == name)


def table1(scenarios: list[Scenario]) -> list[dict[str, Any]]:
    sc = _named(scenarios, TABLE1_MAP)
    s, grid = sc.settings, sc.grid
    rows = []
    for start, goal in TABLE1_ROUTES:
        improved = plan_path(grid, start, goal, s.speed_mps, "astar")
        traditional = plan_path(grid, start, goal, s.speed_mps, "astar-distance")
        rows.append({"start": list(start), "goal": list(goal), "improved_s": improved.travel_time_s,
                     "improved_km": improved.distance_m / 1000, "traditional_s": traditional.travel_time_s,
                     "traditional_km": traditional.distance_m / 1000, "traditional_feasible": traditional.feasible,
                     "improved_cells": improved.cells.tolist(), "traditional_cells": traditional.cells.tolist()})
    return rows


def waypoints(scenarios: list[Scenario]):
    sc = _named(scenarios, WAYPOINT_MAP)
    s, grid = sc.settings, sc.grid
    path = plan_path(grid, s.start.cell, s.goal.cell, s.speed_mps, "neural")
    mission = plan_mission(grid, path, GlideSettings(speed_mps=s.speed_mps, max_depth_m=1000.0))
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
