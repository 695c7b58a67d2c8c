"""`simulate` as a library call: a plan folder in, a run through the truth out, written beside the plan.

The forecast is the grid inside the plan folder; the truth is that grid unless other currents (a product
or a grid-map file, read onto the plan's cells), another seabed, or noise are asked for.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from ..errors import InputFileError, OptionError
from ..export.plan_json import PlanPackage, plan_json_path, read_plan_package
from ..ocean.build import bathymetry_onto, currents_onto
from ..ocean.flow import FlowField
from ..ocean.gridfile import is_grid_file, read_grid
from ..ocean.gridmap import GridMap
from ..sim.commander import ClosedLoop, OpenLoop, Replay
from ..sim.replanner import Replanner
from ..sim.run import fly
from .sim_json import read_replay
from .sim_spec import ReplanSpec, SimRequest, Simulation, TruthSpec

MODES = ("closed-loop", "open-loop")


def _fingerprint(plan_json: Path) -> str | None:
    import hashlib

    try:
        return hashlib.sha256(plan_json.read_bytes()).hexdigest()
    except OSError:
        return None


def _same_plan(replay: Path, recorded: str | None, plan_json: Path, now: str | None) -> None:
    """A replay re-issues commands aimed at the plan's waypoints: only the plan they were issued for will do."""
    if now is not None and recorded != now:
        raise InputFileError(f"{replay} was flown on another plan than {plan_json} holds now (the folder was planned "
                             "again, or the sim.json is older than this check); simulate the plan as it is, or replay "
                             "in a copy of the plan folder the run was flown on")


def _same_cells(truth: GridMap, forecast: GridMap, name: Path) -> None:
    if truth.shape != forecast.shape or abs(truth.cell_size_m - forecast.cell_size_m) > 1e-6:
        raise OptionError(f"{name}: a {truth.cols}x{truth.rows} grid of {truth.cell_size_m:g} m, but the plan's is "
                          f"{forecast.cols}x{forecast.rows} of {forecast.cell_size_m:g} m; give a grid-map file of "
                          "the plan's cells or a product file")


def _spanning(offsets: list[float], horizon: float) -> list[int]:
    """Snapshots from the last at or before the start to the first at or after the horizon, in time order."""
    order = sorted(range(len(offsets)), key=lambda i: offsets[i])
    first = max((i for i in order if offsets[i] <= 0.0), key=lambda i: offsets[i], default=order[0])
    last = min((i for i in order if offsets[i] >= horizon), key=lambda i: offsets[i], default=order[-1])
    return [i for i in order if offsets[first] <= offsets[i] <= offsets[last]]


def truth_flow(package: PlanPackage, truth: TruthSpec) -> FlowField:
    """The truth in time and depth: every snapshot of its currents product that a mission of up to three planned
    durations meets (unless `time` pins one), at each of `depths_m` (else the one depth asked for)."""
    from ..ocean.currents import expand, snapshot_index
    from ..timing import mission_start

    base = package.grid
    if truth.grid is not None:
        base = read_grid(truth.grid)
        _same_cells(base, package.grid, truth.grid)
    if truth.bathymetry is not None:
        base = bathymetry_onto(base, truth.bathymetry)
    source = truth.currents
    if source is not None and is_grid_file(source):
        other = read_grid(source)
        _same_cells(other, package.grid, source)
        base, source = replace(base, u=other.u, v=other.v, time=other.time, series=other.series), None
    if source is None:
        if truth.time is not None or truth.current_depth is not None or truth.depths_m:
            raise OptionError("--time, --current-depth and --truth-depths choose from a currents product; give it "
                              "with --truth-currents FILE")
        flow = FlowField.from_grid(base, package.path.depart_s)
    else:
        index = snapshot_index(source) if truth.time is None else []
        times = [t for t, _ in index]
        start = package.start_time
        offsets = [(mission_start(t, None) - start).total_seconds() for t in times]
        horizon = 3.0 * (package.path.travel_time_s or 0.0)
        chosen = _spanning(offsets, horizon) if len(times) > 1 else []
        if len(chosen) > 1:
            snapshots = [index[i] for i in chosen]
        else:  # one snapshot: the one asked for (--time), or the file's own
            files = expand(source)
            snapshots = [(truth.time, files[0] if truth.time is None or len(files) == 1 else
                          min(snapshot_index(source), key=lambda tf: abs(
                              (mission_start(tf[0], None) - mission_start(truth.time, None)).total_seconds()))[1])]
        levels = [f"{d:g}" for d in truth.depths_m] or [truth.current_depth]
        grids = [currents_onto(base, path, when, truth.time_interp, level) for when, path in snapshots
                 for level in levels]
        flow = FlowField.from_grids(grids, times_s=[offsets[i] for i in chosen] if len(chosen) > 1 else [0.0],
                                    depths_m=list(truth.depths_m) or [0.0])
    if truth.current_noise_mps < 0:
        raise OptionError(f"--current-noise must be zero or more m/s; got {truth.current_noise_mps}")
    if truth.current_noise_mps > 0:
        flow = flow.with_noise(truth.current_noise_mps, truth.seed)
    return flow


def run_simulation(request: SimRequest, replay: Path | None = None,
                   progress: Callable[[float], None] | None = None) -> Simulation:
    """Fly a plan (or replay a recorded run's commands, `request` then comes from its sim.json)."""
    commands = None
    if replay is not None:
        replayed = read_replay(replay)
        request, commands = replayed.request, replayed.commands
    plan_json = plan_json_path(request.plan)
    fingerprint = _fingerprint(plan_json)  # read once: checked against a replay's, recorded in sim.json
    if replay is not None:
        _same_plan(replay, replayed.fingerprint, plan_json, fingerprint)
    if request.mode not in MODES:
        raise OptionError(f"--mode must be one of {', '.join(MODES)}; got '{request.mode}'")
    if not request.dt > 0:
        raise OptionError(f"--dt must be a positive number of seconds; got {request.dt}")
    package = read_plan_package(request.plan)
    mission = package.mission
    if mission is None:
        raise OptionError(f"{request.plan}: this plan has no waypoints (its path cannot be travelled); nothing to fly")
    truth = truth_flow(package, request.truth)
    replanner = None
    if commands is not None:
        commander = Replay(commands)
    elif request.replan is not None:
        if request.mode != "closed-loop":
            raise OptionError("--replan flies closed loop; leave out --mode open-loop")
        commander = replanner = _replanner(package, request.replan)
    elif request.mode == "open-loop":
        commander = OpenLoop(mission)
    else:
        commander = ClosedLoop(mission, FlowField.from_grid(package.grid, package.path.depart_s),
                               acceptance_m=0.5 * package.grid.cell_size_m)
    report = None if progress is None else (lambda k, t: progress(t / max(mission.travel_time_s, 1.0)))
    run = fly(mission, truth, commander, dt=request.dt, progress=report)
    return Simulation(package=package, request=request, run=run, truth=truth, fingerprint=fingerprint,
                      replans=() if replanner is None else tuple(replanner.replans), replay_of=replay)


def _replanner(package: PlanPackage, spec: ReplanSpec) -> Replanner:
    """The plan's own grid as the forecast in force at the start, then each forecast on the plan's cells."""
    from .forecasts import load_forecast, plan_forecast
    from .spec import parse_duration

    every = None if spec.every == "surfacing" else parse_duration(spec.every, "--replan-every")
    forecasts = [plan_forecast(package)] + [load_forecast(package, path) for path in spec.forecasts]
    return Replanner(mission=package.mission, forecasts=forecasts, goal=package.goal_cell, planner=package.planner,
                     glide=package.vehicle, start=package.start_time, every=every)


def default_folder(sim: Simulation) -> Path:
    """Where a run's files go unless told: beside its plan, or a replay's in `replay/` beside the sim.json."""
    if sim.replay_of is not None:
        return Path(sim.replay_of).parent / "replay"
    return plan_json_path(sim.request.plan).resolve().parent


def write_simulation(sim: Simulation, out: Path) -> list[Path]:
    """Commit a run's files (sim.json and its recordings) into the folder in one step."""
    from ..files import dumps, write_all
    from ..record.sim_mcap import write_sim_mcap
    from ..record.sim_rrd import write_sim_rrd
    from .sim_json import sim_document

    package, run, truth = sim.package, sim.run, sim.truth
    mission = package.mission
    text = dumps(sim_document(sim)) + "\n"
    return write_all(out, [("sim.json", lambda p: p.write_text(text, encoding="utf-8")),
                           ("sim.mcap", lambda p: write_sim_mcap(mission, run, sim.replans, package.start_time,
                                                                 truth, package.grid, p)),
                           ("sim.rrd", lambda p: write_sim_rrd(mission, run, truth, package.grid, p, sim.replans))])
