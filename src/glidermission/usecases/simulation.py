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
from ..files import MB, read_text
from ..ocean.flow import FlowField
from ..ocean.truth import truth_flow
from ..sim.commander import ClosedLoop, OpenLoop, Replay
from ..sim.replanner import Replanner
from ..sim.run import fly
from .sim_json import read_replay
from .sim_spec import ReplanSpec, SimRequest, Simulation

MODES = ("closed-loop", "open-loop")


def _fingerprint(plan_json: Path) -> str | None:
    import hashlib

    try:
        return hashlib.sha256(read_text(plan_json, 64 * MB, "plan.json").encode("utf-8")).hexdigest()
    except (OSError, UnicodeDecodeError):
        return None


def _same_plan(replay: Path, recorded: str | None, plan_json: Path, now: str | None) -> None:
    """A replay re-issues commands aimed at the plan's waypoints: only the plan they were issued for will do."""
    if now is not None and recorded != now:
        raise InputFileError(f"{replay} was flown on another plan than {plan_json} holds now (the folder was planned "
                             "again, or the sim.json is older than this check); simulate the plan as it is, or replay "
                             "in a copy of the plan folder the run was flown on")


def run_simulation(request: SimRequest, progress: Callable[[float], None] | None = None) -> Simulation:
    """Fly a plan (or replay a recorded run's commands: `request.replay`'s sim.json then gives the request)."""
    commands, replay = None, request.replay
    if replay is not None:
        replayed = read_replay(replay)
        request, commands = replace(replayed.request, out=request.out), replayed.commands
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
    truth = truth_flow(package.grid, request.truth, package.start_time, package.path.depart_s,
                       3.0 * (package.path.travel_time_s or 0.0))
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
    return Replanner(mission=package.mission, forecasts=forecasts, stops=tuple(package.stops[1:]),
                     planner=package.planner,
                     glide=package.vehicle, start=package.start_time, every=every)


def default_folder(sim: Simulation) -> Path:
    """Where a run's files go: `--out`, else beside its plan, or a replay's in `replay/` beside the sim.json."""
    if sim.request.out is not None:
        return sim.request.out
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
                                                                 truth, package.grid, p, package.zones)),
                           ("sim.rrd", lambda p: write_sim_rrd(mission, run, truth, package.grid, p, sim.replans,
                                                               package.zones))])
