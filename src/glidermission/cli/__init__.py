"""The `glidermission` command: parses options, calls a use case, prints, sets exit codes."""

from __future__ import annotations

import contextlib
import functools
import os
import signal
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from ..errors import GlidermissionError
from ..files import check_file, check_folder
from .options import ENVIRONMENT, OUTPUT, PLANNER, ROUTE, VEHICLE, with_options
from .present import plural

app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, no_args_is_help=True, rich_markup_mode=None,
                  context_settings={"max_content_width": 110},
                  help="Plan time-optimal glider missions through real currents and bathymetry.")
Opt = Optional
PLAN_EXAMPLES = """\b
Examples:
  glidermission plan                                  the bundled demo, into out/
  glidermission plan my_mission.toml --out plans/a    a mission file (see missions/demo.toml)
  glidermission plan --currents oscar.nc --bathymetry gebco.nc --bbox 121,21,125,26 \\
      --start 21.5,122.8 --goal 24.1,123.3 --neighbours 16 --formats json,waypoints,kml
  glidermission plan --grid out/grid.nc --start-cell 187,55 --goal-cell 238,343 --out again
"""
SIMULATE_EXAMPLES = """\b
Examples:
  glidermission simulate out                          fly out/'s commands closed loop in its own currents
  glidermission simulate out --mode open-loop --current-noise 0.05
  glidermission simulate out --replan --forecast day2.nc --forecast day3.nc
  glidermission simulate --replay out/sim.json
"""
VEHICLE_EXAMPLES = """\b
Examples:
  glidermission vehicle --plan out --speedup 1000     in out/'s grid, on udpin:127.0.0.1:14550
  glidermission vehicle --listen tcpin:127.0.0.1:5760 --signing-passphrase my-key
  glidermission vehicle --listen /dev/ttyUSB0,57600   behind a serial radio
"""
UPLOAD_EXAMPLES = """\b
Examples:
  glidermission upload out                            the plan folder's mission, checked item by item
  glidermission upload out --monitor                  start it and follow it to the end
  glidermission upload out/mission.waypoints --to tcp:127.0.0.1:5760
  glidermission upload out --to /dev/ttyUSB0,57600 --signing-passphrase my-key
"""
Given = dict[tuple[str, str], Any]


def user_errors(command: Callable[..., Any]) -> Callable[..., Any]:
    """Print a GlidermissionError on one line and exit 2 (1 when the mission is infeasible); never a traceback."""

    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return command(*args, **kwargs)
        except GlidermissionError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(getattr(exc, "exit_code", 2)) from None
        except KeyboardInterrupt:
            typer.echo("interrupted; nothing was written", err=True)
            raise typer.Exit(130) from None

    return wrapper


def _interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


class _Quiet:
    """Stands in for a progress bar when stderr is not a terminal (logs and pipes stay clean)."""

    def __enter__(self) -> _Quiet:
        return self

    def __exit__(self, *exc: object) -> None:
        return None

    def update(self, n: int) -> None:
        return None


def stage(text: str) -> None:
    """Say what a long run is doing, on a terminal only (pipes and logs get the results alone)."""
    if sys.stderr.isatty():
        typer.echo(f"… {text}", err=True)


def progress_bar(length: int, label: str):
    """A progress bar on a terminal; nothing on a pipe or in a log."""
    if sys.stderr.isatty():
        return typer.progressbar(length=length, label=label, file=sys.stderr, show_eta=True)
    return _Quiet()


def _version(value: bool) -> None:
    if value:
        from .. import __version__

        typer.echo(f"glidermission {__version__}")
        raise typer.Exit()


@app.callback()
def root(
    version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                          help="Print the version and exit.")] = False,
) -> None:
    """Plan time-optimal glider missions through real currents and bathymetry."""


@app.command(epilog=PLAN_EXAMPLES)
@user_errors
@with_options(ENVIRONMENT, ROUTE, VEHICLE, PLANNER, OUTPUT)
def plan(
    mission: Annotated[Opt[Path], typer.Argument(help="Mission TOML file (default: the bundled demo).")] = None,
    *,
    given: Given,
) -> None:
    """Plan a time-optimal mission and write it into the output folder."""
    from ..usecases.planning import plan as make_plan
    from ..usecases.planning import skipped_formats, write_package
    from ..usecases.spec import mission_spec
    from .present import plan_lines

    spec = mission_spec(mission, given)
    check_folder(spec.output.dir)
    worker = None
    if "rrd" in spec.output.formats:
        from ..record.rrd_worker import RrdWorker

        with contextlib.suppress(OSError):  # no second process here: plan.rrd is written in this one
            worker = RrdWorker()  # loads the Rerun SDK on another core while the plan is made
    try:
        package = make_plan(spec, progress=stage)
        written = write_package(package, spec.output.formats, spec.output.dir, progress=stage,
                                rrd_writer=None if worker is None else worker.write_plan)
    finally:
        if worker is not None:
            worker.close()
    for line in plan_lines(package, written, skipped_formats(package, spec.output.formats)):
        typer.echo(line)
    if not package.path.feasible:
        raise typer.Exit(1)


GRID_OPTIONS = tuple(o for o in ENVIRONMENT if o.key not in ("grid", "current_ratio"))


@app.command("grid")
@user_errors
@with_options(GRID_OPTIONS)
def grid_command(
    out: Annotated[Path, typer.Option(help="Grid-map file to write.")] = Path("grid.nc"),
    *,
    given: Given,
) -> None:
    """Bring currents and bathymetry onto a metric grid and write the grid-map file."""
    from ..ocean.build import build_grid
    from ..ocean.gridfile import write_grid
    from ..usecases.spec import MissionSpec, resolve

    check_file(out)
    grid = build_grid(resolve(MissionSpec(), given).environment)
    write_grid(grid, out)
    when = grid.time or "n/a"
    if grid.series is not None:
        from ..timing import iso, mission_start

        last = iso(mission_start(grid.time, None), grid.series.end_s)
        when = f"{len(grid.series)} snapshots from {grid.time} to {last}"
    typer.echo(f"{grid.cols}x{grid.rows} cells of {grid.cell_size_m:g} m, {grid.water.mean() * 100:.0f}% water, "
               f"max current {grid.max_current():.2f} m/s, time {when}")
    if grid.filled_cells:
        typer.echo(f"  currents filled ({grid.fill}) into the product's coastal gap on "
                   f"{plural(grid.filled_cells, 'water cell')}")
    typer.echo(f"  wrote {out}")


@app.command(epilog=SIMULATE_EXAMPLES)
@user_errors
def simulate(
    plan_dir: Annotated[Opt[Path], typer.Argument(help="A plan folder (holding plan.json and its grid).")] = None,
    replay: Annotated[Opt[Path], typer.Option(help="Re-issue the commands recorded in a sim.json.")] = None,
    mode: Annotated[str, typer.Option(help="closed-loop (steer from each fix) or open-loop.")] = "closed-loop",
    dt: Annotated[float, typer.Option(help="Integration step, s.")] = 10.0,
    truth_currents: Annotated[Opt[Path], typer.Option(
        help="Currents the vehicle really meets: a product file (every snapshot the mission meets) or a grid-map "
             "file.")] = None,
    grid: Annotated[Opt[Path], typer.Option(help="A grid-map file of the plan's cells the vehicle really meets "
                                                 "(currents and seabed).")] = None,
    bathymetry: Annotated[Opt[Path], typer.Option(help="The seabed the vehicle really meets (a product file).")
                          ] = None,
    time: Annotated[Opt[str], typer.Option(help="Pin one snapshot of --truth-currents (ISO 8601).")] = None,
    time_interp: Annotated[str, typer.Option(help="nearest or linear, for --time.")] = "nearest",
    current_depth: Annotated[Opt[str], typer.Option(help="Depth M or mean:M of --truth-currents.")] = None,
    truth_depths: Annotated[Opt[str], typer.Option(
        help="Depth levels (m, comma-separated) of a 3-D --truth-currents product flown through.")] = None,
    current_noise: Annotated[float, typer.Option(help="Smooth random error added to the truth, m/s.")] = 0.0,
    seed: Annotated[int, typer.Option(help="Seed of --current-noise.")] = 0,
    replan: Annotated[bool, typer.Option("--replan", help="Re-plan at the surface, from the fix to the goal, with the "
                                                          "newest forecast issued by then.")] = False,
    forecast: Annotated[Opt[list[Path]], typer.Option(
        help="A forecast for --replan (product or grid-map file; repeat the option). Its issue time is its "
             "forecast_reference_time or time_coverage_start attribute, else its first time step.")] = None,
    replan_every: Annotated[str, typer.Option(help="surfacing (default) or a duration such as 6h.")] = "surfacing",
    out: Annotated[Opt[Path], typer.Option(help="Output folder (default: the plan folder, or DIR/replay).")] = None,
) -> None:
    """Fly a plan's commands through the currents (or other currents) and record the run."""
    from ..errors import OptionError
    from ..usecases.sim_spec import ReplanSpec, SimRequest, TruthSpec
    from ..usecases.simulation import default_folder, run_simulation, write_simulation
    from .present import simulation_lines

    if plan_dir is None and replay is None:
        raise OptionError("give a plan folder (PLAN_DIR) or --replay sim.json")
    if out is not None:
        check_folder(out)
    try:
        depths = tuple(float(d) for d in truth_depths.split(",")) if truth_depths else ()
    except ValueError:
        raise OptionError(f"--truth-depths '{truth_depths}' must be metres separated by commas, e.g. 0,100,500") \
            from None
    if any(d < 0 for d in depths) or list(depths) != sorted(depths):
        raise OptionError("--truth-depths must be zero or more metres, shallowest first")
    truth = TruthSpec(currents=truth_currents, grid=grid, bathymetry=bathymetry, time=time, time_interp=time_interp,
                      current_depth=current_depth, depths_m=depths, current_noise_mps=current_noise, seed=seed)
    if (forecast or replan_every != "surfacing") and not replan:
        raise OptionError("--forecast and --replan-every go with --replan")
    plan_again = ReplanSpec(tuple(forecast or ()), replan_every) if replan else None
    request = SimRequest(plan=plan_dir or Path("."), mode=mode, dt=dt, truth=truth, replan=plan_again)
    with progress_bar(1000, "flying") as bar:
        shown = [0]

        def progress(fraction: float) -> None:
            step = int(1000 * min(fraction, 1.0)) - shown[0]
            if step > 0:
                bar.update(step)
                shown[0] += step

        sim = run_simulation(request, replay=replay, progress=progress)
        progress(1.0)
    written = write_simulation(sim, out or default_folder(sim))
    for line in simulation_lines(sim, written):
        typer.echo(line)
    if not sim.run.arrived:
        raise typer.Exit(1)


KeyOpt = Annotated[Opt[str], typer.Option("--signing-key", help="MAVLink 2 signing key, 64 hex digits.")]
PassOpt = Annotated[Opt[str], typer.Option("--signing-passphrase", help="Signing key as sha256(passphrase).")]
VEHICLE_ENVIRONMENT = tuple(o for o in ENVIRONMENT if o.key not in ("time_interp", "crs", "current_ratio"))


@app.command(epilog=VEHICLE_EXAMPLES)
@user_errors
@with_options(VEHICLE_ENVIRONMENT, VEHICLE)
def vehicle(
    listen: Annotated[str, typer.Option(help="Where to listen: udpin:HOST:PORT, tcpin:HOST:PORT or a serial device "
                                             "such as /dev/ttyUSB0,57600.")] = "udpin:127.0.0.1:14550",
    plan: Annotated[Opt[Path], typer.Option("--plan", help="Fly in this plan folder's grid with its vehicle "
                                                           "settings.")] = None,
    speedup: Annotated[float, typer.Option(help="Simulated seconds per wall-clock second.")] = 1.0,
    signing_key: KeyOpt = None,
    signing_passphrase: PassOpt = None,
    log: Annotated[Opt[Path], typer.Option(help="Record the vehicle's telemetry to this MCAP file.")] = None,
    mode: Annotated[str, typer.Option(help="closed-loop: steer for each waypoint from the fix; open-loop: hold the "
                                           "mission's headings.")] = "closed-loop",
    duration: Annotated[Opt[float], typer.Option(help="Stop after this many wall-clock seconds.")] = None,
    surface_wait: Annotated[float, typer.Option(help="Wall-clock seconds at the surface after each surfacing, for a "
                                                     "ground station to send a new mission.")] = 0.0,
    *,
    given: Given,
) -> None:
    """Run a simulated glider that speaks MAVLink 2 and flies the missions it is given."""
    import time as clock

    from ..errors import OptionError
    from ..link.mavconn import link_kind
    from ..link.mavconn import signing_key as derive
    from ..usecases.flying import vehicle_world
    from ..vehicle.flight import MODES
    from ..vehicle.glider import SimulatedGlider

    link_kind(listen, "vehicle")
    key = derive(signing_key, signing_passphrase)
    if not speedup > 0:
        raise OptionError(f"--speedup must be positive; got {speedup}")
    if mode not in MODES:
        raise OptionError(f"--mode must be closed-loop or open-loop; got '{mode}'")
    if plan is not None and any(k[0] == "environment" for k in given):
        raise OptionError("--plan brings its own grid; leave out --grid, --currents and the other environment options")
    world, glide = vehicle_world(plan, given)
    if not surface_wait >= 0:
        raise OptionError(f"--surface-wait must be zero or more seconds; got {surface_wait}")
    glider = SimulatedGlider(listen, world, glide, speedup=speedup, key=key, log_path=log, mode=mode,
                             surface_wait=surface_wait, echo=typer.echo)
    typer.echo(f"simulated glider on {listen} (system 1, component 1), {world.cols}x{world.rows} cells, "
               f"speedup {speedup:g}{', signing on' if key else ''}; Ctrl-C stops it")
    signal.signal(signal.SIGTERM, lambda *_: glider.stop())  # finish the log on a plain kill too
    with contextlib.suppress(KeyboardInterrupt):
        glider.serve(until=None if duration is None else clock.monotonic() + duration)
    if key:
        typer.echo(f"rejected {glider.rejected} unsigned or wrongly signed messages")


@app.command(epilog=UPLOAD_EXAMPLES)
@user_errors
def upload(
    mission: Annotated[Path, typer.Argument(help="A plan folder, mission.waypoints or mission.plan.")],
    to: Annotated[str, typer.Option(help="The vehicle's link: udpout:HOST:PORT (send to it), udpin:HOST:PORT (wait "
                                         "for it), tcp:HOST:PORT, tcpin:HOST:PORT, or a serial device such as "
                                         "/dev/ttyUSB0,57600 (a radio).")] = "udpout:127.0.0.1:14550",
    signing_key: KeyOpt = None,
    signing_passphrase: PassOpt = None,
    start: Annotated[bool, typer.Option(help="Start the mission once it is verified.")] = False,
    monitor: Annotated[bool, typer.Option(help="Follow the mission to its end (implies --start).")] = False,
    record: Annotated[Opt[Path], typer.Option(help="Telemetry MCAP file for --monitor.")] = None,
    timeout: Annotated[float, typer.Option(help="Seconds to wait for the vehicle's heartbeat.")] = 10.0,
    deadline: Annotated[Opt[float], typer.Option(help="Seconds the upload and its read-back may take in all "
                                                      "(default: 10 + 0.5 per item).")] = None,
    replan: Annotated[bool, typer.Option("--replan", help="With --monitor: at each surfacing re-plan from the fix "
                                                          "with the newest forecast in --forecast-dir and upload "
                                                          "it.")] = False,
    forecast_dir: Annotated[Opt[Path], typer.Option(help="The folder forecasts arrive in (NetCDF files), for "
                                                         "--replan.")] = None,
) -> None:
    """Upload a mission over MAVLink, download it back and check it item by item."""
    from ..link.mavconn import signing_key as derive
    from ..usecases.upload import UploadEvents, UploadRequest
    from ..usecases.upload import upload as send
    from .present import UploadPresenter

    if replan and forecast_dir is None:
        from ..errors import OptionError

        raise OptionError("--replan needs --monitor, --forecast-dir DIR and a plan folder (not a mission file)")
    request = UploadRequest(mission=mission, to=to, key=derive(signing_key, signing_passphrase), start=start,
                            monitor=monitor, record=record, timeout_s=timeout, deadline_s=deadline,
                            forecast_dir=forecast_dir if replan else None)
    with progress_bar(1, "uploading") as bar:
        shown = UploadPresenter(typer.echo, bar)
        previous = signal.signal(signal.SIGTERM, _interrupt)  # a plain kill finishes the recording too
        try:
            flown = send(request, UploadEvents(progress=shown.progress, uploaded=shown.uploaded, started=shown.started,
                                               following=shown.following, report=shown.report, say=typer.echo))
        except KeyboardInterrupt:
            if shown.followed:
                typer.echo(f"interrupted; the telemetry so far is recorded to {request.telemetry}", err=True)
                raise typer.Exit(130) from None
            raise
        finally:
            signal.signal(signal.SIGTERM, previous)
    for line in shown.finished(flown, request.telemetry):
        typer.echo(line)
    if flown.failed:
        typer.echo(f"the mission failed: {flown.last_word}", err=True)
        raise typer.Exit(1)


@app.command("export")
@user_errors
def export_command(
    plan_dir: Annotated[Path, typer.Argument(help="A plan folder written by 'glidermission plan'.")],
    formats: Annotated[str, typer.Option(help="Comma-separated: geojson, waypoints, plan, mcap, rrd, slocum, "
                                              "seaglider, kml.")] = "slocum,seaglider,kml",
    out: Annotated[Opt[Path], typer.Option(help="Folder for the files (default: the plan folder).")] = None,
) -> None:
    """Write more formats from an existing plan folder, without planning again."""
    from ..export.plan_json import read_plan_package
    from ..usecases.planning import skipped_formats, write_package
    from ..usecases.spec import parse_formats

    wanted = tuple(f for f in parse_formats(formats) if f != "json")  # plan.json is the folder's own
    package = read_plan_package(plan_dir)
    folder = out or (plan_dir if plan_dir.is_dir() else plan_dir.parent)
    check_folder(folder)
    for target in write_package(package, wanted, folder, progress=stage, replace_folder=False):
        typer.echo(f"  wrote {target}")
    for note in skipped_formats(package, wanted):
        typer.echo(f"  not written: {note}")


@app.command()
@user_errors
def review(
    path: Annotated[Path, typer.Argument(help="A .rrd recording or an output folder holding one.")],
) -> None:
    """Open a recording in the Rerun viewer, or print the command that opens it elsewhere."""
    from ..record.review import open_or_explain

    typer.echo(open_or_explain(path))


@app.command()
@user_errors
@with_options(ENVIRONMENT, ROUTE, VEHICLE, PLANNER, OUTPUT)
def ensemble(
    mission: Annotated[Opt[Path], typer.Argument(help="Mission TOML file (default: the bundled demo).")] = None,
    members: Annotated[Opt[list[Path]], typer.Option(help="One file per member (repeat the option).")] = None,
    perturb: Annotated[int, typer.Option(help="Make N members by adding smooth noise to the one environment.")] = 0,
    current_noise: Annotated[float, typer.Option(help="The noise of --perturb, m/s (std per component).")] = 0.0,
    seed: Annotated[int, typer.Option(help="Seed of --perturb.")] = 0,
    scheduler: Annotated[Opt[str], typer.Option(help="tcp://HOST:PORT of a dask scheduler (default: a local cluster, "
                                                     "one process per core).")] = None,
    workers: Annotated[Opt[int], typer.Option(help="Processes of the local cluster.")] = None,
    *,
    given: Given,
) -> None:
    """Plan one mission over every member of an ensemble (and every departure of a window) on dask.distributed."""
    from ..usecases.ensemble import EnsembleSpec, run_ensemble, write_ensemble
    from ..usecases.spec import mission_spec, resolve
    from .present import ensemble_lines

    spec = mission_spec(mission, given, own_environment=bool(members))
    spec = resolve(spec, {("output", "dir"): given.get(("output", "dir")) or Path("ensemble")})
    check_folder(spec.output.dir)
    ens = EnsembleSpec(members=tuple(members or ()), perturb=perturb, current_noise_mps=current_noise, seed=seed,
                       scheduler=scheduler, workers=workers)
    shown = [0]

    def progress(done: int, total: int) -> None:  # a line every tenth, also in logs and pipes
        if done == total or done * 10 // total > shown[0]:
            shown[0] = done * 10 // total
            typer.echo(f"… planned {done}/{total}", err=True)

    result = run_ensemble(spec, ens, progress)
    written = write_ensemble(spec, result, spec.output.dir)
    for line in ensemble_lines(result, written):
        typer.echo(line)


experiment_app = typer.Typer(help="Reproduce published experiments.", no_args_is_help=True)
app.add_typer(experiment_app, name="experiment")


@experiment_app.command("paper")
@user_errors
def experiment_paper(
    out: Annotated[Path, typer.Option(help="Folder for report.md, results.json and the figures.")] = Path(
        "experiment"),
    repeats: Annotated[int, typer.Option(help="Repetitions of each planning-time measurement.")] = 5,
) -> None:
    """The paper's ten maps: planning time, three current modes, Table 1 and the 71x158 waypoints."""
    from ..errors import OptionError
    from ..experiment.paper import run

    if repeats < 1:
        raise OptionError("--repeats must be at least 1")
    check_folder(out)
    run(out, repeats=repeats, log=typer.echo)
    typer.echo(f"wrote {out}/report.md, results.json and four figures")


QUICK_EXIT = ("plan",)  # every file committed and flushed when the command returns; nothing left for atexit


def main() -> None:
    """The console script. After `plan` the process leaves without the interpreter's teardown: unloading numba's
    LLVM takes 0.15-0.25 s, a sixth of the everyday command, and `plan` has nothing left to finish by then."""
    try:
        app(prog_name="glidermission")
        code: int | str | None = 0
    except SystemExit as exc:
        code = exc.code
    if len(sys.argv) > 1 and sys.argv[1] in QUICK_EXIT and (code is None or isinstance(code, int)):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code or 0)
    sys.exit(code)

