"""`ensemble`: one mission over every member of an ensemble (and every departure of a window), on dask.distributed.

One task per member × departure; each member's grid goes to the workers once (broadcast scatter, so a worker that
dies loses no data and its tasks are retried elsewhere); an infeasible member is reported, not fatal. Then the
most robust route: of the members' own optimal routes (the best departure), flown closed loop through every
member, the one that arrives in the most members, and of those the one whose worst arrival there is earliest
(a member that no route crosses would otherwise make every route equally bad).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, replace
from datetime import datetime
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import OptionError, PlanningError
from ..ocean.gridmap import GridMap
from ..plan import PlannerSpec, plan_path
from ..timing import iso, mission_start
from ..travel.mission import GlideSettings, Mission, plan_mission
from .spec import MissionSpec

ROBUST_CANDIDATES = 8  # the members' routes tried through every member
MAX_TASKS = 100_000
RESUBMITS = 3  # a task whose result died with its worker before it was fetched is run again, this often
ROBUST = "robust"  # the subfolder holding the most robust route's plan folder


@dataclass(frozen=True)
class EnsembleSpec:
    """How an ensemble is made (files, a member dimension or perturbations) and where it runs."""
    members: tuple[Path, ...] = ()  # one file per member (products or grid-map files)
    perturb: int = 0  # or: this many members made by adding smooth noise to the one environment
    current_noise_mps: float = 0.0
    seed: int = 0
    scheduler: str | None = None  # tcp://HOST:PORT of a running cluster; None: a local one
    workers: int | None = None  # processes of the local cluster (default: one per core)


@dataclass(frozen=True)
class Member:
    """One member of an ensemble: its name and its grid."""
    name: str
    grid: GridMap


def _noisy(grid: GridMap, sigma: float, seed: int) -> GridMap:
    from scipy.ndimage import gaussian_filter

    rng = np.random.default_rng(seed)

    def smooth() -> np.ndarray:
        field = gaussian_filter(rng.normal(size=grid.shape), 8.0, mode="wrap")
        return field * (sigma / max(field.std(), 1e-12))

    return replace(grid, u=grid.u + smooth(), v=grid.v + smooth(), series=None)


def members(spec: MissionSpec, ens: EnsembleSpec) -> list[Member]:
    """Every member on one grid: files given one by one, a member dimension, or perturbations of one field."""
    from ..ocean.build import build_grid, load_environment
    from ..ocean.currents import member_count
    from ..ocean.gridfile import grid_members, is_grid_file, read_grid

    env = spec.environment
    speed = spec.vehicle.speed_mps
    out: list[Member] = []
    if ens.members:
        for path in ens.members:
            grid = read_grid(path) if is_grid_file(path) else build_grid(replace(env, currents=Path(path)))
            out.append(Member(Path(path).name, grid))
    elif ens.perturb:
        if not ens.current_noise_mps > 0:
            raise OptionError("--perturb needs --current-noise σ (m/s) > 0")
        base = load_environment(env, speed, spec.vehicle.min_water_m)
        out = [Member(f"perturbed-{i}", _noisy(base, ens.current_noise_mps, ens.seed + i)) for i in range(ens.perturb)]
    elif env.grid is not None:
        out = [Member(f"member-{i}", read_grid(env.grid, i)) for i in range(grid_members(env.grid))]
    elif env.currents is not None:
        from ..ocean.build import check_sources

        check_sources(env)
        out = [Member(f"member-{i}", build_grid(env, i)) for i in range(member_count(env.currents))]
    else:
        raise OptionError("no ensemble: give --grid or --currents with a member dimension, --members F..., or "
                          "--perturb N --current-noise σ")
    first = out[0].grid
    for m in out[1:]:
        if m.grid.shape != first.shape or abs(m.grid.cell_size_m - first.cell_size_m) > 1e-6:
            raise OptionError(f"member {m.name}: a {m.grid.cols}x{m.grid.rows} grid, the first is "
                              f"{first.cols}x{first.rows}; every member must be on the same cells")
    if env.current_ratio is not None:
        out = [Member(m.name, m.grid.with_current_ratio(env.current_ratio, speed)) for m in out]
    return [Member(m.name, m.grid.glidable_for(spec.vehicle.min_water_m)) for m in out]


# ---- the tasks, run on the workers --------------------------------------------------------------------------------

def plan_member(grid: GridMap, member: int, start: tuple[int, int], goal: tuple[int, int], depart: tuple[str, float],
                planner: PlannerSpec, glide: GlideSettings) -> tuple[dict[str, Any], Mission | None]:
    """One member × departure: its optimal route, what it costs, and which worker planned it."""
    from distributed import get_worker

    try:
        worker = get_worker().address
    except ValueError:  # called in this process, not on a worker
        worker = "local"
    row: dict[str, Any] = {"member": member, "depart_utc": depart[0], "worker": worker,
                           "feasible": False, "travel_time_s": None, "distance_m": None, "surfacings": None,
                           "note": ""}
    try:
        path = plan_path(grid, start, goal, glide.speed_mps, planner, depart[1])
        mission = plan_mission(grid, path, glide) if path.feasible else None
    except PlanningError as exc:
        row["note"] = str(exc)
        return row, None
    row.update(feasible=mission is not None, travel_time_s=path.travel_time_s, distance_m=path.distance_m,
               surfacings=None if mission is None else mission.cycle_count, cells=path.cells.tolist())
    return row, mission


def fly_through(mission: Mission, forecast: GridMap, truth: GridMap, depart_s: float) -> float:
    """The candidate's mission flown closed loop (steering by its own forecast) through one member: the arrival
    time, inf if it does not arrive."""
    from ..ocean.flow import FlowField
    from ..sim.commander import ClosedLoop
    from ..sim.run import fly

    pilot = ClosedLoop(mission, FlowField.from_grid(forecast, depart_s), acceptance_m=0.5 * forecast.cell_size_m)
    run = fly(mission, FlowField.from_grid(truth, depart_s), pilot)
    return run.duration_s if run.arrived else math.inf


# ---- the client ---------------------------------------------------------------------------------------------------

@dataclass
class EnsembleResult:
    """An ensemble's outcome: every member × departure, the statistics and the robust route."""
    members: list[Member]
    rows: list[dict[str, Any]]
    departures: list[datetime]
    summary: dict[str, Any]
    robust: dict[str, Any] | None
    robust_mission: Mission | None
    start: tuple[int, int]
    goal: tuple[int, int]


def _client(ens: EnsembleSpec):
    from distributed import Client, LocalCluster

    if ens.scheduler:
        try:
            return Client(ens.scheduler, timeout=10), None
        except OSError as exc:
            raise OptionError(f"--scheduler {ens.scheduler}: cannot reach it ({exc}); is the scheduler running?") \
                from None
    cluster = LocalCluster(n_workers=ens.workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    return Client(cluster), cluster


def _percentiles(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"p10_s": None, "p50_s": None, "p90_s": None}
    p10, p50, p90 = np.percentile(values, [10, 50, 90])
    return {"p10_s": float(p10), "p50_s": float(p50), "p90_s": float(p90)}


def run_ensemble(spec: MissionSpec, ens: EnsembleSpec, progress: Callable[[int, int], None] | None = None,
                 client: Any = None) -> EnsembleResult:
    """Plan every member × departure on the cluster, then choose the most robust route."""
    from .planning import departures, resolve_endpoint

    spec.vehicle.check()
    ms = members(spec, ens)
    first = ms[0].grid
    start = resolve_endpoint(first, spec.route.start, "start", spec.route.snap_distance_m).cell
    goal = resolve_endpoint(first, spec.route.goal, "goal", spec.route.snap_distance_m).cell
    start_time = mission_start(spec.output.start_time, None) if spec.output.start_time else None
    times = departures(spec, first, start_time)
    if len(ms) * len(times) > MAX_TASKS:
        raise OptionError(f"{len(ms)} members × {len(times)} departures is more than {MAX_TASKS} tasks; take a "
                          "longer --depart-step")
    t0 = mission_start(None, first.time)
    own = client is None
    cluster = None
    if own:
        client, cluster = _client(ens)
    try:
        shared = Shared(client, [m.grid for m in ms])
        tasks = []
        for i in range(len(ms)):
            for when in times:
                depart = (iso(when), (when - t0).total_seconds() if first.series is not None else 0.0)
                tasks.append((plan_member, Item(i), i, start, goal, depart, spec.planner, spec.vehicle))
        rows, missions = [], {}
        for row, mission in _results(shared, tasks, progress):
            rows.append(row)
            missions[(row["member"], row["depart_utc"])] = mission
        rows.sort(key=lambda r: (r["member"], r["depart_utc"]))
        summary = _summary(rows, times)
        robust, robust_mission = _robust(shared, ms, rows, missions, summary, first, t0)
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()
    return EnsembleResult(ms, rows, times, summary, robust, robust_mission, start, goal)


@dataclass(frozen=True)
class Item:
    """In a task's arguments: shared item i (a member's grid, a route), as it is on the cluster when the task is
    submitted."""

    index: int


class Shared:
    """The members' grids (and the routes tried through them) on every worker, scattered again from here when a
    dead worker took the last copy."""

    def __init__(self, client: Any, grids: list[GridMap]):
        self.client = client
        self.items: list[Any] = list(grids)
        self.futures = client.scatter(self.items, broadcast=True)

    def add(self, item: Any) -> Item:
        self.items.append(item)
        self.futures.append(self.client.scatter(item, broadcast=True))
        return Item(len(self.items) - 1)

    def refresh(self) -> None:
        for i, fut in enumerate(self.futures):
            if fut.status != "finished":
                self.futures[i] = self.client.scatter(self.items[i], broadcast=True)

    def submit(self, task: tuple) -> Any:
        args = [self.futures[a.index] if isinstance(a, Item) else a for a in task]
        return self.client.submit(*args, retries=3, pure=False)


def _results(shared: Shared, tasks: list[tuple], progress: Callable[[int, int], None] | None = None) -> list[Any]:
    """Run every task (function, *arguments); a worker that dies takes its tasks and its finished but unfetched
    results with it, and sometimes the grids they need: all are run again elsewhere (the scheduler's retries cover
    only the first), the grids scattered again."""
    from distributed import as_completed
    from distributed.client import FutureCancelledError

    futures = {shared.submit(task): n for n, task in enumerate(tasks)}
    tries = dict.fromkeys(range(len(tasks)), 0)
    out: dict[int, Any] = {}
    pending = as_completed(futures)
    for f in pending:
        n = futures.pop(f)
        try:
            out[n] = f.result()
        except (FutureCancelledError, OSError) as exc:
            tries[n] += 1
            if tries[n] > RESUBMITS:
                raise PlanningError(f"ensemble task {n} was lost {tries[n]} times with its workers ({exc}); "
                                    "check the cluster's workers") from None
            shared.refresh()
            again = shared.submit(tasks[n])
            futures[again] = n
            pending.add(again)
            continue
        if progress is not None:
            progress(len(out), len(tasks))
    return [out[n] for n in range(len(tasks))]


def _summary(rows: list[dict[str, Any]], times: list[datetime]) -> dict[str, Any]:
    per = []
    for when in times:
        stamp = iso(when)
        these = [r for r in rows if r["depart_utc"] == stamp]
        feasible = [r["travel_time_s"] for r in these if r["feasible"]]
        per.append({"depart_utc": stamp, "feasible_share": len(feasible) / max(len(these), 1),
                    **_percentiles(feasible)})
    best = min((p for p in per if p["p50_s"] is not None), key=lambda p: p["p50_s"], default=None)
    feasible = [r["travel_time_s"] for r in rows if r["feasible"]]
    return {"runs": len(rows), "feasible_share": len(feasible) / max(len(rows), 1), **_percentiles(feasible),
            "departures": per, "best_departure": None if best is None else best["depart_utc"]}


def _robust(shared: Shared, ms, rows, missions, summary, first, t0):
    """Of up to ROBUST_CANDIDATES members' routes at the best departure (those nearest the median), the one whose
    worst arrival over all members, flown closed loop, is earliest."""
    best = summary["best_departure"]
    if best is None:
        return None, None
    these = sorted((r for r in rows if r["depart_utc"] == best and r["feasible"]), key=lambda r: r["travel_time_s"])
    median = summary["departures"][[p["depart_utc"] for p in summary["departures"]].index(best)]["p50_s"]
    chosen = sorted(these, key=lambda r: abs(r["travel_time_s"] - median))[:ROBUST_CANDIDATES]
    depart_s = (mission_start(best, None) - t0).total_seconds() if first.series is not None else 0.0
    tasks, whose = [], []
    for r in chosen:
        mission = shared.add(missions[(r["member"], best)])
        for truth in range(len(ms)):
            tasks.append((fly_through, mission, Item(r["member"]), Item(truth), depart_s))
            whose.append(r["member"])
    arrivals: dict[int, list[float]] = {}
    for c, arrival in zip(whose, _results(shared, tasks)):
        arrivals.setdefault(c, []).append(arrival)

    def score(c: int) -> tuple[int, float]:  # arrives in the most members, then the earliest worst arrival there
        done = [a for a in arrivals[c] if math.isfinite(a)]
        return -len(done), max(done) if done else math.inf

    c = min(arrivals, key=score)

    def entry(k: int) -> dict[str, Any]:
        count, worst = score(k)
        return {"member": k, "arrives_in": -count, "worst_arrival_s": None if not math.isfinite(worst) else worst}

    return ({"name": ms[c].name, "depart_utc": best, "members": len(ms), **entry(c),
             "candidates": [entry(k) for k in sorted(arrivals)]}, missions[(c, best)])


def ensemble_document(result: EnsembleResult) -> dict[str, Any]:
    """ensemble.json as data."""
    return {"members": [m.name for m in result.members], "departures": [iso(d) for d in result.departures],
            "start_cell": list(result.start), "goal_cell": list(result.goal), "results": result.rows,
            "summary": result.summary, "robust": result.robust}


def figure(result: EnsembleResult, path: Path) -> None:
    """ensemble.png: the distribution of travel times per departure, and every member's route on the map."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5))
    for d in result.summary["departures"]:
        values = sorted(r["travel_time_s"] / 3600 for r in result.rows
                        if r["depart_utc"] == d["depart_utc"] and r["feasible"])
        if values:
            ax1.step(values, np.arange(1, len(values) + 1) / len(values), where="post", label=d["depart_utc"][:16])
    ax1.set_xlabel("travel time (h)")
    ax1.set_ylabel("share of members arrived")
    ax1.set_title("Arrival over the ensemble")
    ax1.grid(alpha=0.3)
    if len(result.summary["departures"]) <= 12:
        ax1.legend(fontsize=7)
    grid = result.members[0].grid
    ax2.imshow(np.where(grid.water, np.nan, 1.0), origin="lower", cmap="Greys", vmin=0, vmax=1)
    best = result.summary["best_departure"]
    for r in result.rows:
        if r["feasible"] and r["depart_utc"] == best:
            cells = np.array(r["cells"])
            ax2.plot(cells[:, 0], cells[:, 1], lw=0.8, alpha=0.6)
    if result.robust_mission is not None:
        w = result.robust_mission.waypoints
        ax2.plot((w.x_m - grid.x[0]) / grid.cell_size_m, (w.y_m - grid.y[0]) / grid.cell_size_m, "k-", lw=2,
                 label=f"most robust: {result.robust['name']}")
        ax2.legend(fontsize=8)
    ax2.plot(*result.start, "go")
    ax2.plot(*result.goal, "r*", ms=12)
    ax2.set_title(f"Every member's route (departure {best[:16] if best else '—'})")
    ax2.set_xlabel("x (column)")
    ax2.set_ylabel("y (row)")
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=100)
    plt.close(fig)



def write_ensemble(spec: MissionSpec, result: EnsembleResult, out: Path) -> list[Path]:
    """ensemble.json, ensemble.png and, in robust/, the plan folder of the most robust route."""
    from ..export.plan_json import PlanPackage
    from ..files import dumps, write_all, write_into
    from .planning import package_jobs

    text = dumps(ensemble_document(result)) + "\n"
    jobs = [("ensemble.json", lambda p: p.write_text(text, encoding="utf-8")),
            ("ensemble.png", lambda p: figure(result, p))]
    if result.robust is not None:
        m = result.members[result.robust["member"]]
        when = mission_start(result.robust["depart_utc"], None)
        t0 = mission_start(None, m.grid.time)
        depart = (when - t0).total_seconds() if m.grid.series is not None else 0.0
        path = plan_path(m.grid, result.start, result.goal, spec.vehicle.speed_mps, spec.planner, depart)
        package = PlanPackage(grid=m.grid, path=path, mission=result.robust_mission, start_cell=result.start,
                              goal_cell=result.goal, start_time=when, vehicle=spec.vehicle, planner=spec.planner,
                              environment=spec.environment, mission_file=spec.source)
        robust = package_jobs(package, spec.output.formats)
        jobs.append((ROBUST, lambda p: write_into(p, robust)))
    written = write_all(out, jobs, keep=lambda name: name not in ("ensemble.json", "ensemble.png", ROBUST))
    return written[:2] + [out / ROBUST / name for name, _ in (robust if result.robust is not None else [])]
