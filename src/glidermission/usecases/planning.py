"""`plan` as a library call: a MissionSpec in, a PlanPackage out, and the package written as a plan folder."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

from ..errors import OptionError, PlanningError
from ..export.plan_json import PlanPackage, read_plan_package
from ..files import check_folder
from ..ocean.build import load_environment
from ..ocean.gridmap import GridMap
from ..plan import CellPath
from ..plan.planners import check_spec
from ..plan.route import Stretch, plan_route
from ..plan.zones import avoiding
from ..timing import iso, mission_start
from ..travel import flown_mission
from .outputs import GEOREFERENCED, REGISTRY, PlanOutputs
from .spec import MissionSpec, parse_duration
from .stops import Stops, resolve_stops, zones_of

MAX_DEPARTURES = 1000


def _silent(stage: str) -> None:
    return None


def _check_georeferenced(grid: GridMap, formats: tuple[str, ...]) -> tuple[str, ...]:
    """The glider formats asked for; they are refused on a grid without a crs."""
    glider = tuple(f for f in formats if f in GEOREFERENCED)
    if glider and grid.crs is None:
        from ..export.glider_files import not_georeferenced

        raise not_georeferenced(glider)
    return glider


def departures(spec: MissionSpec, grid: GridMap, start_time: datetime | None) -> list[datetime]:
    """The departures to plan: every step of --depart-window, else the mission start (default: the currents' time)."""
    route = spec.route
    if route.depart_window is None:
        return [start_time or mission_start(None, grid.time)]
    if grid.series is None:
        raise OptionError("--depart-window needs currents that change in time; add --time-varying")
    first, _, last = route.depart_window.partition("/")
    if not first or not last:
        raise OptionError(f"--depart-window '{route.depart_window}' must be START/END, e.g. "
                          "2016-01-26T00:00Z/2016-01-28T00:00Z")
    a, b = mission_start(first, None), mission_start(last, None)
    if b < a:
        raise OptionError(f"--depart-window '{route.depart_window}': the end is before the start")
    step = parse_duration(route.depart_step)
    count = int((b - a).total_seconds() // step) + 1
    if count > MAX_DEPARTURES:
        raise OptionError(f"--depart-window with --depart-step {route.depart_step} makes {count} departures; "
                          f"at most {MAX_DEPARTURES}: take a longer step")
    return [a + timedelta(seconds=i * step) for i in range(count)]


def _ordered(spec: MissionSpec, grid: GridMap, stops: Stops, depart_s: float,
             progress: Callable[[str], None]) -> Stops:
    """The via points in the order asked for: as given, or the fastest (plan/order.py)."""
    if spec.route.via_order != "best" or len(stops.vias) < 2:
        return stops
    from ..plan.order import MAX_ORDERED, best_order, stretch_times

    if len(stops.vias) > MAX_ORDERED:
        raise OptionError(f"--via-order best orders at most {MAX_ORDERED} via points (it plans every stretch between "
                          f"two of them); {len(stops.vias)} given: give them in order (--via-order as-given)")
    times = stretch_times(grid, stops.cells, spec.vehicle.speed_mps, spec.planner, depart_s, progress)
    return replace(stops, vias=tuple(stops.vias[i - 1] for i in best_order(times)))


Tried = tuple[CellPath, tuple[Stretch, ...]]


def plan(spec: MissionSpec, progress: Callable[[str], None] = _silent) -> PlanPackage:
    """Load the environment, plan the route (every departure of a window, keeping the earliest arrival) through its
    via points and around its no-go zones, and cut it into glide cycles; raises GlidermissionError on bad input."""
    check_spec(spec.planner)
    spec.vehicle.check()
    zones = zones_of(spec.route.avoid)  # before the environment: a bad zone file is told at once
    start_time = mission_start(spec.output.start_time, None) if spec.output.start_time else None
    env = spec.environment
    if env.time_varying and env.time is None and (start_time or spec.route.depart_window):
        first = spec.route.depart_window.partition("/")[0] if spec.route.depart_window else spec.output.start_time
        env = replace(env, time=f"{first}/")  # read the forecast from the (first) departure on
    progress("reading the environment")
    grid = load_environment(env, spec.vehicle.speed_mps, spec.vehicle.min_water_m)
    _check_georeferenced(grid, spec.output.formats)  # before the search, not after it
    grid = avoiding(grid, zones)
    stops = resolve_stops(grid, spec.route, zones)
    t0 = mission_start(None, grid.time)
    speed = spec.vehicle.speed_mps
    tried: list[tuple[datetime, Tried | None]] = []
    failure = None
    whens = departures(spec, grid, start_time)

    def seconds(when: datetime) -> float:  # after the first snapshot, where the currents change in time
        return (when - t0).total_seconds() if grid.series is not None else 0.0

    stops = _ordered(spec, grid, stops, seconds(whens[0]), progress)
    for when in whens:
        depart_s = seconds(when)
        progress(f"planning on {grid.cols}x{grid.rows} cells with {spec.planner.algorithm}, departing {iso(when)}")
        try:
            tried.append((when, plan_route(grid, stops.cells, speed, spec.planner, depart_s, zones, progress)))
        except PlanningError as exc:
            if spec.route.depart_window is None:
                raise
            failure = exc
            tried.append((when, None))
    feasible = [(w, p) for w, p in tried if p is not None and p[0].feasible]
    if not feasible and failure is not None:
        raise type(failure)(f"no departure of --depart-window reaches the goal: {failure}")
    when, (path, stretches) = min(feasible, key=lambda wp: wp[0] + timedelta(seconds=wp[1][0].travel_time_s)) \
        if feasible else tried[0]
    progress("cutting the path into glide cycles")
    path, mission = flown_mission(grid, path, spec.vehicle) if path.feasible else (path, None)
    table = tuple((iso(w), None if p is None else p[0].travel_time_s) for w, p in tried) if len(tried) > 1 else ()
    return PlanPackage(grid=grid, path=path, mission=mission, start_cell=stops.start.cell, goal_cell=stops.goal.cell,
                       start_time=when, vehicle=spec.vehicle, planner=spec.planner, environment=env,
                       mission_file=spec.source, departures=table, start_snap=stops.start, goal_snap=stops.goal,
                       zones=zones, vias=stops.vias, stretches=stretches, via_order=spec.route.via_order)


def _why_no_mission_outputs(package: PlanPackage) -> str | None:
    if package.mission is None:
        return "the path cannot be travelled, so it has no mission"
    if package.mission.waypoints.lat is None:
        return "the grid has no crs, so waypoints have no latitude/longitude"
    return None


def skipped_formats(package: PlanPackage, formats: tuple[str, ...]) -> list[str]:
    """Requested outputs that this plan cannot have, and why (printed by the CLI)."""
    wanted = [f for f in formats if REGISTRY[f].needs_mission]
    reason = _why_no_mission_outputs(package)
    return [f"{', '.join(wanted)}: {reason}"] if wanted and reason else []


RUN_OUTPUTS = frozenset({"sim.json", "sim.mcap", "sim.rrd", "telemetry.mcap", "replay"})  # simulate, upload


def is_plan_output(name: str) -> bool:
    """Whether a file in a plan folder was written by a plan or a run (and so is replaced by the next)."""
    return name in RUN_OUTPUTS or any(f.writes(name) for f in REGISTRY.values())


def _numbered(name: str) -> bool:
    return any(f.numbered and f.writes(name) for f in REGISTRY.values())


def package_jobs(package: PlanPackage, formats: tuple[str, ...]) -> list[tuple[str, Callable[[Path], Any]]]:
    """The files of a plan folder, as (name, writer) pairs for one commit, each format's from its module."""
    _check_georeferenced(package.grid, formats)
    out = PlanOutputs(package)
    mission_ok = _why_no_mission_outputs(package) is None
    return [job for f in formats if mission_ok or not REGISTRY[f].needs_mission for job in REGISTRY[f].jobs(out)]


def write_package(package: PlanPackage, formats: tuple[str, ...], out: Path,
                  progress: Callable[[str], None] = _silent, replace_folder: bool = True) -> list[Path]:
    """Commit the plan folder in one step: the complete old set or the complete new set, never a mix.

    A new plan (`replace_folder`) drops every output of an earlier run it did not rewrite (mission files, glider
    files, simulations, telemetry); adding formats to a plan keeps them, but for numbered Slocum files it renumbers.
    """
    from ..files import write_all

    jobs = package_jobs(package, formats)
    renumbered = any(_numbered(name) for name, _ in jobs)
    if replace_folder:
        def keep(name: str) -> bool:
            return not is_plan_output(name)
    else:
        def keep(name: str) -> bool:
            return not (renumbered and _numbered(name))
    progress(f"writing {', '.join(name for name, _ in jobs)}")
    return write_all(out, jobs, keep)


@dataclass(frozen=True)
class PlanFolder:
    """A plan folder written: its package, the files written, and the outputs asked for that the plan cannot have
    (with why)."""

    package: PlanPackage
    written: list[Path]
    skipped: list[str]


def plan_folder(spec: MissionSpec, progress: Callable[[str], None] = _silent) -> PlanFolder:
    """`plan`: plan and commit the plan folder."""
    check_folder(spec.output.dir)
    package = plan(spec, progress)
    written = write_package(package, spec.output.formats, spec.output.dir, progress=progress)
    return PlanFolder(package, written, skipped_formats(package, spec.output.formats))


def export_folder(plan_dir: Path, given: dict[tuple[str, str], Any],
                  progress: Callable[[str], None] = _silent) -> PlanFolder:
    """`export`: more formats from a plan folder (usecases.flags: EXPORT), without planning again; the files it has
    are kept."""
    from .flags import section

    return _export(plan_dir, progress, **section(given, "export"))


def _export(plan_dir: Path, progress: Callable[[str], None], formats: tuple[str, ...] = ("slocum", "seaglider", "kml"),
            out: Path | None = None) -> PlanFolder:
    wanted = tuple(f for f in formats if f != "json")  # plan.json is the folder's own
    package = read_plan_package(plan_dir)
    folder = out or (plan_dir if plan_dir.is_dir() else plan_dir.parent)
    check_folder(folder)
    written = write_package(package, wanted, folder, progress=progress, replace_folder=False)
    return PlanFolder(package, written, skipped_formats(package, wanted))
