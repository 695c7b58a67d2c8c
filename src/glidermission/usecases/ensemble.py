"""`ensemble`: one mission over every member of an ensemble (and every departure of a window), on dask.distributed.

One task per member × departure; each member's grid goes to the workers once (broadcast scatter, so a worker that
dies loses no data and its tasks are retried elsewhere); an infeasible member is reported, not fatal. Then the
most robust route: of the members' own optimal routes (the best departure), flown closed loop through every
member, the one that arrives in the most members, and of those the one whose worst arrival there is earliest
(a member that no route crosses would otherwise make every route equally bad).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from datetime import datetime
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import OptionError, PlanningError
from ..ocean.gridmap import GridMap
from ..plan import CellPath, PlannerSpec
from ..plan.route import plan_route
from ..timing import iso, mission_start
from ..travel.flown import flown_mission
from ..travel.mission import GlideSettings, Mission
from .cluster import Item, Shared, open_client, run_tasks
from .ensemble_members import EnsembleSpec, Member, members
from .ensemble_results import (
    Candidate,
    DepartureStats,
    EnsembleResult,
    EnsembleSummary,
    MemberRun,
    Percentiles,
    RobustChoice,
)
from .spec import MissionSpec, mission_spec

ROBUST_CANDIDATES = 8  # the members' routes tried through every member
ROBUST_SURFACINGS = 2  # a route arrives in a member only within this many times its planned surfacings (+ 5)
MAX_TASKS = 100_000
ROBUST = "robust"  # the subfolder holding the most robust route's plan folder


def ensemble_specs(mission: Path | None, given: dict[tuple[str, str], Any]) -> tuple[MissionSpec, EnsembleSpec]:
    """The mission and the ensemble of the command line (usecases.flags: ENSEMBLE); output into ensemble/."""
    from ..files import check_folder
    from .flags import section

    ens = EnsembleSpec(**section(given, "ensemble"))
    spec = mission_spec(mission, {("output", "dir"): Path("ensemble"), **given}, own_environment=bool(ens.members))
    check_folder(spec.output.dir)
    return spec, ens


# ---- the tasks, run on the workers --------------------------------------------------------------------------------

def plan_member(grid: GridMap, member: int, stops: list[tuple[int, int]], depart: tuple[str, float],
                planner: PlannerSpec, glide: GlideSettings) -> tuple[MemberRun, CellPath | None, Mission | None]:
    """One member × departure: its optimal route, what it costs, and which worker planned it."""
    from distributed import get_worker

    try:
        worker = get_worker().address
    except ValueError:  # called in this process, not on a worker
        worker = "local"
    try:
        path, _ = plan_route(grid, stops, glide.speed_mps, planner, depart[1])
        path, mission = flown_mission(grid, path, glide) if path.feasible else (path, None)
    except PlanningError as exc:
        return MemberRun(member, depart[0], worker, note=str(exc)), None, None
    run = MemberRun(member, depart[0], worker, feasible=mission is not None, travel_time_s=path.travel_time_s,
                    distance_m=path.distance_m, surfacings=None if mission is None else mission.cycle_count,
                    cells=np.asarray(path.cells))
    return run, path, mission


def fly_through(mission: Mission, forecast: GridMap, truth: GridMap, depart_s: float) -> float:
    """The candidate's mission flown closed loop (steering by its own forecast) through one member: the arrival
    time, inf if it does not arrive within ROBUST_SURFACINGS times its surfacings (no robust route needs more)."""
    from ..ocean.flow import FlowField
    from ..sim.commander import ClosedLoop
    from ..sim.run import fly

    pilot = ClosedLoop(mission, FlowField.from_grid(forecast, depart_s), acceptance_m=0.5 * forecast.cell_size_m,
                       max_surfacings=ROBUST_SURFACINGS * mission.cycle_count + 5)
    run = fly(mission, FlowField.from_grid(truth, depart_s), pilot)
    return run.duration_s if run.arrived else math.inf


# ---- the client ---------------------------------------------------------------------------------------------------

def run_ensemble(spec: MissionSpec, ens: EnsembleSpec, progress: Callable[[int, int], None] | None = None,
                 client: Any = None) -> EnsembleResult:
    """Plan every member × departure on the cluster, then choose the most robust route."""
    from ..plan.zones import avoiding
    from .planning import departures
    from .stops import resolve_stops, zones_of

    spec.vehicle.check()
    zones = zones_of(spec.route.avoid)
    ms = [Member(m.name, avoiding(m.grid, zones)) for m in members(spec, ens)]
    first = ms[0].grid
    stops = resolve_stops(first, spec.route, zones)
    start, goal = stops.start.cell, stops.goal.cell
    start_time = mission_start(spec.output.start_time, None) if spec.output.start_time else None
    times = departures(spec, first, start_time)
    if len(ms) * len(times) > MAX_TASKS:
        raise OptionError(f"{len(ms)} members × {len(times)} departures is more than {MAX_TASKS} tasks; take a "
                          "longer --depart-step")
    t0 = mission_start(None, first.time)
    own = client is None
    cluster = None
    if own:
        client, cluster = open_client(ens.scheduler, ens.workers)
    try:
        shared = Shared(client, [m.grid for m in ms])
        tasks = []
        for i in range(len(ms)):
            for when in times:
                depart = (iso(when), (when - t0).total_seconds() if first.series is not None else 0.0)
                tasks.append((plan_member, Item(i), i, stops.cells, depart, spec.planner, spec.vehicle))
        runs, routes = [], {}
        for run, path, mission in run_tasks(shared, tasks, progress):
            runs.append(run)
            routes[(run.member, run.depart_utc)] = (path, mission)
        runs.sort(key=lambda r: (r.member, r.depart_utc))
        summary = _summary(runs, times)
        robust = _robust(shared, ms, runs, routes, summary, first, t0)
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()
    return EnsembleResult(ms, runs, times, summary, robust, start, goal, zones, stops.vias)


def _summary(runs: list[MemberRun], times: list[datetime]) -> EnsembleSummary:
    per = []
    for when in times:
        stamp = iso(when)
        these = [r for r in runs if r.depart_utc == stamp]
        feasible = [r.travel_time_s for r in these if r.feasible]
        per.append(DepartureStats(stamp, len(feasible) / max(len(these), 1), Percentiles.of(feasible)))
    best = min((p for p in per if p.times.p50_s is not None), key=lambda p: p.times.p50_s, default=None)
    feasible = [r.travel_time_s for r in runs if r.feasible]
    return EnsembleSummary(runs=len(runs), feasible_share=len(feasible) / max(len(runs), 1),
                           times=Percentiles.of(feasible), departures=tuple(per),
                           best_departure=None if best is None else best.depart_utc)


def _robust(shared: Shared, ms: list[Member], runs: list[MemberRun], routes: dict, summary: EnsembleSummary,
            first: GridMap, t0: datetime) -> RobustChoice | None:
    """Of up to ROBUST_CANDIDATES members' routes at the best departure (those nearest the median), the one that
    arrives in the most members, flown closed loop, and of those the one whose worst arrival there is earliest."""
    best = summary.best_departure
    if best is None:
        return None
    these = sorted((r for r in runs if r.depart_utc == best and r.feasible), key=lambda r: r.travel_time_s)
    median = next(p for p in summary.departures if p.depart_utc == best).times.p50_s
    chosen = sorted(these, key=lambda r: abs(r.travel_time_s - median))[:ROBUST_CANDIDATES]
    depart_s = (mission_start(best, None) - t0).total_seconds() if first.series is not None else 0.0
    tasks, whose = [], []
    for r in chosen:
        mission = shared.add(routes[(r.member, best)][1])
        for truth in range(len(ms)):
            tasks.append((fly_through, mission, Item(r.member), Item(truth), depart_s))
            whose.append(r.member)
    arrivals: dict[int, list[float]] = {}
    for c, arrival in zip(whose, run_tasks(shared, tasks)):
        arrivals.setdefault(c, []).append(arrival)

    def candidate(k: int) -> Candidate:
        done = [a for a in arrivals[k] if math.isfinite(a)]
        return Candidate(k, len(done), max(done) if done else None)

    def score(c: Candidate) -> tuple[int, float]:  # arrives in the most members, then the earliest worst arrival
        return -c.arrives_in, math.inf if c.worst_arrival_s is None else c.worst_arrival_s

    candidates = tuple(candidate(k) for k in sorted(arrivals))
    win = min(candidates, key=score)
    path, mission = routes[(win.member, best)]
    return RobustChoice(name=ms[win.member].name, depart_utc=best, members=len(ms), chosen=win,
                        candidates=candidates, path=path, mission=mission)


def write_ensemble(spec: MissionSpec, result: EnsembleResult, out: Path) -> list[Path]:
    """ensemble.json, ensemble.png and, in robust/, the plan folder of the most robust route."""
    from ..export.plan_json import PlanPackage
    from ..files import dumps, write_all, write_into
    from .ensemble_figure import figure
    from .ensemble_json import ensemble_document
    from .planning import package_jobs

    text = dumps(ensemble_document(result)) + "\n"
    jobs = [("ensemble.json", lambda p: p.write_text(text, encoding="utf-8")),
            ("ensemble.png", lambda p: figure(result, p))]
    robust = []
    if result.robust is not None:
        r = result.robust
        package = PlanPackage(grid=result.members[r.chosen.member].grid, path=r.path, mission=r.mission,
                              start_cell=result.start, goal_cell=result.goal,
                              start_time=mission_start(r.depart_utc, None), vehicle=spec.vehicle,
                              planner=spec.planner, environment=spec.environment, mission_file=spec.source,
                              zones=result.zones, vias=result.vias)
        robust = package_jobs(package, spec.output.formats)
        jobs.append((ROBUST, lambda p: write_into(p, robust)))
    written = write_all(out, jobs, keep=lambda name: name not in ("ensemble.json", "ensemble.png", ROBUST))
    return written[:2] + [out / ROBUST / name for name, _ in robust]
