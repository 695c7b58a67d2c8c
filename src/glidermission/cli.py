"""The `glidermission` command: parses options, calls the pipeline, prints, sets exit codes."""

from __future__ import annotations

import contextlib
import functools
import signal
import sys
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from .errors import GlidermissionError

app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, no_args_is_help=True,
                  help="Plan time-optimal glider missions through real currents and bathymetry.")


def user_errors(command: Callable[..., Any]) -> Callable[..., Any]:
    """Print a GlidermissionError on one line and exit 2; never a traceback for bad input."""

    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return command(*args, **kwargs)
        except GlidermissionError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(2) from None
        except KeyboardInterrupt:
            typer.echo("interrupted; nothing was written", err=True)
            raise typer.Exit(130) from None

    return wrapper


def format_duration(seconds: float) -> str:
    days, rest = divmod(seconds, 86400.0)
    hours = rest / 3600.0
    return f"{int(days)} d {hours:.1f} h" if days else f"{hours:.2f} h"


Opt = Optional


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
    if sys.stderr.isatty():
        return typer.progressbar(length=length, label=label, file=sys.stderr, show_eta=True)
    return _Quiet()


def _version(value: bool) -> None:
    if value:
        from . import __version__

        typer.echo(f"glidermission {__version__}")
        raise typer.Exit()


@app.callback()
def root(
    version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                          help="Print the version and exit.")] = False,
) -> None:
    """Plan time-optimal glider missions through real currents and bathymetry."""


# Options shared by every command that builds an environment.
GridOpt = Annotated[Opt[Path], typer.Option("--grid", help="Grid-map NetCDF file (see the README).")]
CurrentsOpt = Annotated[Opt[Path], typer.Option("--currents", help="Currents NetCDF (OSCAR, Copernicus, HYCOM, CF).")]
BathyOpt = Annotated[Opt[Path], typer.Option("--bathymetry", help="Bathymetry NetCDF (GEBCO, ETOPO, CF depth).")]
BboxOpt = Annotated[Opt[str], typer.Option("--bbox", help="W,S,E,N in degrees (any longitude convention).")]
CellOpt = Annotated[Opt[float], typer.Option("--cell-size", help="Grid cell size, m (default 1000).")]
TimeOpt = Annotated[Opt[str], typer.Option("--time", help="ISO 8601 time of the current snapshot.")]
InterpOpt = Annotated[Opt[str], typer.Option("--time-interp", help="nearest (default) or linear.")]
DepthOpt = Annotated[Opt[str], typer.Option("--current-depth",
                                            help="Current at M metres, or mean:M (average 0..M m).")]
CrsOpt = Annotated[Opt[str], typer.Option("--crs", help="Metric CRS (default: azimuthal equidistant on the box).")]
RatioOpt = Annotated[Opt[str], typer.Option(
    "--current-ratio", help="Rescale currents to max|Vc| = R·Vg; or strong (2.5), middle (1.5), weak (0.5).")]


def environment_options(grid, currents, bathymetry, bbox, cell_size, time, time_interp, current_depth, crs,
                        current_ratio) -> dict[str, Any]:
    """Command-line environment options as Settings fields (None = not given)."""
    from .settings import parse_bbox, parse_current_ratio

    return dict(grid=grid, currents=currents, bathymetry=bathymetry,
                bbox=None if bbox is None else parse_bbox(bbox), cell_size_m=cell_size, time=time,
                time_interp=time_interp, current_depth=current_depth, crs=crs,
                current_ratio=None if current_ratio is None else parse_current_ratio(current_ratio))


@app.command()
@user_errors
def plan(
    mission: Annotated[Opt[Path], typer.Argument(help="Mission TOML file (default: the bundled demo).")] = None,
    grid: GridOpt = None,
    currents: CurrentsOpt = None,
    bathymetry: BathyOpt = None,
    bbox: BboxOpt = None,
    cell_size: CellOpt = None,
    time: TimeOpt = None,
    time_interp: InterpOpt = None,
    current_depth: DepthOpt = None,
    crs: CrsOpt = None,
    current_ratio: RatioOpt = None,
    start: Annotated[Opt[str], typer.Option(help="Start LAT,LON (snapped to the nearest water cell).")] = None,
    goal: Annotated[Opt[str], typer.Option(help="Goal LAT,LON (snapped to the nearest water cell).")] = None,
    start_cell: Annotated[Opt[str], typer.Option(help="Start cell X,Y (0-based column,row).")] = None,
    goal_cell: Annotated[Opt[str], typer.Option(help="Goal cell X,Y (0-based column,row).")] = None,
    speed: Annotated[Opt[float], typer.Option(help="Vehicle still-water speed Vg, m/s.")] = None,
    max_depth: Annotated[Opt[float], typer.Option(help="Deepest dive the vehicle allows (λ), m; default 1000.")] = None,
    bottom_clearance: Annotated[Opt[float], typer.Option(help="Water kept under each dive, m; default 10.")] = None,
    glide_ratio: Annotated[Opt[float], typer.Option(help="Dive depth / horizontal length of a cycle; 0.2.")] = None,
    min_dive_depth: Annotated[Opt[float], typer.Option(help="Shallowest dive worth gliding, m; default 10.")] = None,
    algorithm: Annotated[Opt[str], typer.Option(help="astar | neural | astar-distance.")] = None,
    neural_gamma: Annotated[Opt[float], typer.Option(help="Neural grid γ (weight exp(-γ·t)).")] = None,
    neural_beta: Annotated[Opt[float], typer.Option(help="Neural grid β of g, in (0, 1].")] = None,
    neural_v: Annotated[Opt[float], typer.Option(help="Neural grid external input v (>= 1).")] = None,
    out: Annotated[Opt[Path], typer.Option(help="Output folder (default: out).")] = None,
    formats: Annotated[Opt[str], typer.Option(help="Comma-separated outputs to write (default: all).")] = None,
    start_time: Annotated[Opt[str], typer.Option(help="Mission start, ISO 8601 UTC (default: the currents' time).")
                          ] = None,
) -> None:
    """Plan a time-optimal mission and write it into the output folder."""
    from . import pipeline
    from .settings import Endpoint, Settings, load_mission, parse_cell, parse_formats, parse_latlon

    if mission is not None:
        settings = load_mission(mission)
    elif grid is None and currents is None and bathymetry is None:
        settings = load_mission(pipeline.demo_mission())
    else:
        settings = Settings()
    endpoints: dict[str, Any] = {}
    for name, cell, latlon in (("start", start_cell, start), ("goal", goal_cell, goal)):
        if cell is not None:
            endpoints[name] = Endpoint(cell=parse_cell(cell, f"--{name}-cell"))
        elif latlon is not None:
            endpoints[name] = Endpoint(latlon=parse_latlon(latlon, f"--{name}"))
    if grid is not None or currents is not None:  # an environment on the command line replaces the file's
        settings = replace(settings, grid=None, currents=None, bathymetry=None)
    settings = settings.override(
        **environment_options(grid, currents, bathymetry, bbox, cell_size, time, time_interp, current_depth, crs,
                              current_ratio),
        **endpoints, speed_mps=speed, max_depth_m=max_depth, bottom_clearance_m=bottom_clearance,
        glide_ratio=glide_ratio, min_dive_depth_m=min_dive_depth, start_time=start_time, algorithm=algorithm,
        neural_gamma=neural_gamma, neural_beta=neural_beta, neural_v=neural_v, out=out,
        formats=None if formats is None else parse_formats(formats),
    )
    result = pipeline.plan(settings, progress=stage)
    written = pipeline.write_outputs(result, settings.out, progress=stage)
    path = result.path
    typer.echo(f"{path.algorithm}: {len(path.cells)} cells on a {result.grid.cols}x{result.grid.rows} grid "
               f"from {result.start[0]},{result.start[1]} to {result.goal[0]},{result.goal[1]}")
    if path.feasible:
        typer.echo(f"  travel time {format_duration(path.travel_time_s)} ({path.travel_time_s:.0f} s), "
                   f"distance {path.distance_m / 1000:.1f} km")
    else:
        x, y = path.cells[path.infeasible_step]
        typer.echo(f"  NOT FEASIBLE: step {path.infeasible_step} from cell {x},{y} cannot be travelled against "
                   f"the current; distance {path.distance_m / 1000:.1f} km")
    extra = f", {path.iterations} sweeps" if path.iterations is not None else ""
    typer.echo(f"  planner runtime {path.runtime_s * 1000:.1f} ms, {path.expanded} cells expanded{extra}")
    if result.mission is not None:
        m = result.mission
        dives = m.waypoints.dive_depth_m[:-1]
        typer.echo(f"  {len(m.waypoints)} surfacing waypoints on {len(m.legs.bounds)} legs, dive depth "
                   f"{dives.min() if dives.size else 0:.1f}-{dives.max() if dives.size else 0:.1f} m")
    for target in written:
        typer.echo(f"  wrote {target}")
    for note in pipeline.skipped_formats(result):
        typer.echo(f"  not written: {note}")


@app.command("grid")
@user_errors
def grid_command(
    currents: CurrentsOpt = None,
    bathymetry: BathyOpt = None,
    bbox: BboxOpt = None,
    cell_size: CellOpt = None,
    time: TimeOpt = None,
    time_interp: InterpOpt = None,
    current_depth: DepthOpt = None,
    crs: CrsOpt = None,
    out: Annotated[Path, typer.Option(help="Grid-map file to write.")] = Path("grid.nc"),
) -> None:
    """Bring currents and bathymetry onto a metric grid and write the grid-map file."""
    from .ocean.build import build_grid
    from .ocean.gridfile import write_grid
    from .pipeline import sources
    from .settings import Settings

    settings = Settings().override(**environment_options(None, currents, bathymetry, bbox, cell_size, time,
                                                         time_interp, current_depth, crs, None))
    grid = build_grid(sources(settings))
    write_grid(grid, out)
    water = grid.water
    typer.echo(f"{grid.cols}x{grid.rows} cells of {grid.cell_size_m:g} m, {water.mean() * 100:.0f}% water, "
               f"max current {grid.max_current():.2f} m/s, time {grid.time or 'n/a'}")
    typer.echo(f"  wrote {out}")


@app.command()
@user_errors
def simulate(
    plan_dir: Annotated[Opt[Path], typer.Argument(help="Output folder of 'plan' (holding plan.json).")] = None,
    replay: Annotated[Opt[Path], typer.Option(help="Re-issue the commands recorded in a sim.json.")] = None,
    mode: Annotated[str, typer.Option(help="closed-loop (re-plan each cycle from the fix) or open-loop.")
                    ] = "closed-loop",
    dt: Annotated[float, typer.Option(help="Integration step, s.")] = 10.0,
    truth_currents: Annotated[Opt[Path], typer.Option(help="Currents the vehicle really meets (file or grid).")
                              ] = None,
    current_noise: Annotated[float, typer.Option(help="Smooth random error added to the truth, m/s.")] = 0.0,
    seed: Annotated[int, typer.Option(help="Seed of --current-noise.")] = 0,
    truth_depths: Annotated[Opt[str], typer.Option(
        help="Depth levels (m, comma-separated) of a 3-D truth product the vehicle flies through.")] = None,
    grid: GridOpt = None,
    currents: CurrentsOpt = None,
    bathymetry: BathyOpt = None,
    bbox: BboxOpt = None,
    cell_size: CellOpt = None,
    time: TimeOpt = None,
    time_interp: InterpOpt = None,
    current_depth: DepthOpt = None,
    crs: CrsOpt = None,
    out: Annotated[Opt[Path], typer.Option(help="Output folder (default: the plan folder, or DIR/replay).")] = None,
) -> None:
    """Fly a plan's commands through the currents (or other currents) and record the run."""
    from .errors import OptionError
    from .sim.simulate import SimRequest, run_simulation, write_simulation

    if plan_dir is None and replay is None:
        raise OptionError("give a plan folder (PLAN_DIR) or --replay sim.json")
    env = environment_options(grid, currents, bathymetry, bbox, cell_size, time, time_interp, current_depth, crs,
                              None)
    env.pop("current_ratio")
    try:
        depths = tuple(float(d) for d in truth_depths.split(",")) if truth_depths else ()
    except ValueError:
        raise OptionError(f"--truth-depths '{truth_depths}' must be metres separated by commas, e.g. 0,100,500") \
            from None
    if any(d < 0 for d in depths) or list(depths) != sorted(depths):
        raise OptionError("--truth-depths must be zero or more metres, shallowest first")
    request = SimRequest(plan=plan_dir or Path("."), mode=mode, dt=dt, environment=env,
                         truth_currents=truth_currents, current_noise=current_noise, seed=seed,
                         truth_depths=depths)
    with progress_bar(1000, "flying") as bar:
        shown = [0]

        def progress(fraction: float) -> None:
            step = int(1000 * min(fraction, 1.0)) - shown[0]
            if step > 0:
                bar.update(step)
                shown[0] += step

        plan, run, document = run_simulation(request, replay=replay, progress=progress)
        progress(1.0)
    target = out or ((replay.parent / "replay") if replay is not None else plan.source.parent)
    written = write_simulation(plan, run, document, target)
    typer.echo(f"{run.outcome}: {'arrived' if run.arrived else 'did not arrive'}, final error "
               f"{run.final_error_m:.0f} m, {len(run.surfacings)} surfacings, flown {format_duration(run.duration_s)} "
               f"vs planned {format_duration(plan.travel_time_s)}")
    for event in run.events:
        typer.echo(f"  event: {event['message']}")
    for path in written:
        typer.echo(f"  wrote {path}")


KeyOpt = Annotated[Opt[str], typer.Option("--signing-key", help="MAVLink 2 signing key, 64 hex digits.")]
PassOpt = Annotated[Opt[str], typer.Option("--signing-passphrase", help="Signing key as sha256(passphrase).")]


@app.command()
@user_errors
def vehicle(
    listen: Annotated[str, typer.Option(help="Where to listen (loopback by default).")] = "udpin:127.0.0.1:14550",
    grid: GridOpt = None,
    currents: CurrentsOpt = None,
    bathymetry: BathyOpt = None,
    bbox: BboxOpt = None,
    cell_size: CellOpt = None,
    time: TimeOpt = None,
    current_depth: DepthOpt = None,
    speedup: Annotated[float, typer.Option(help="Simulated seconds per wall-clock second.")] = 1.0,
    signing_key: KeyOpt = None,
    signing_passphrase: PassOpt = None,
    log: Annotated[Opt[Path], typer.Option(help="Record the vehicle's telemetry to this MCAP file.")] = None,
    mode: Annotated[str, typer.Option(help="closed-loop: steer for each waypoint from the fix; open-loop: hold the "
                                           "mission's headings.")] = "closed-loop",
    duration: Annotated[Opt[float], typer.Option(help="Stop after this many wall-clock seconds.")] = None,
) -> None:
    """Run a simulated glider that speaks MAVLink 2 and flies the missions it is given."""
    import time as clock

    from . import pipeline
    from .link.mavconn import check_url
    from .link.mavconn import signing_key as derive
    from .link.vehicle import SimulatedGlider
    from .settings import Settings, load_mission

    check_url(listen, "udpin")
    key = derive(signing_key, signing_passphrase)
    if not speedup > 0:
        from .errors import OptionError

        raise OptionError(f"--speedup must be positive; got {speedup}")
    given = grid is not None or currents is not None
    settings = (Settings() if given else load_mission(pipeline.demo_mission())).override(
        **environment_options(grid, currents, bathymetry, bbox, cell_size, time, None, current_depth, None, None))
    world = pipeline.load_environment(settings)
    if mode not in ("closed-loop", "open-loop"):
        from .errors import OptionError

        raise OptionError(f"--mode must be closed-loop or open-loop; got '{mode}'")
    glider = SimulatedGlider(listen, world, speedup=speedup, key=key, log_path=log, mode=mode)
    typer.echo(f"simulated glider on {listen} (system 1, component 1), {world.cols}x{world.rows} cells, "
               f"speedup {speedup:g}{', signing on' if key else ''}; Ctrl-C stops it")
    signal.signal(signal.SIGTERM, lambda *_: glider.stop())  # finish the log on a plain kill too
    with contextlib.suppress(KeyboardInterrupt):
        glider.serve(until=None if duration is None else clock.monotonic() + duration)
    if key:
        typer.echo(f"rejected {glider.rejected} unsigned or wrongly signed messages")


@app.command()
@user_errors
def upload(
    mission: Annotated[Path, typer.Argument(help="An output folder, mission.waypoints or mission.plan.")],
    to: Annotated[str, typer.Option(help="The vehicle's address.")] = "udpout:127.0.0.1:14550",
    signing_key: KeyOpt = None,
    signing_passphrase: PassOpt = None,
    start: Annotated[bool, typer.Option(help="Start the mission once it is verified.")] = False,
    monitor: Annotated[bool, typer.Option(help="Follow the mission to its end (implies --start).")] = False,
    record: Annotated[Opt[Path], typer.Option(help="Telemetry MCAP file for --monitor.")] = None,
    timeout: Annotated[float, typer.Option(help="Seconds to wait for the vehicle's heartbeat.")] = 10.0,
) -> None:
    """Upload a mission over MAVLink, download it back and check it item by item."""
    import time

    from .export.mission_files import read_mission_file
    from .link.client import GroundStation, verify
    from .link.client import monitor as follow
    from .link.mavconn import check_url
    from .link.mavconn import signing_key as derive

    check_url(to, "udpout")
    items = read_mission_file(mission)
    key = derive(signing_key, signing_passphrase)
    gs = GroundStation(to, key)
    try:
        gs.wait_vehicle(timeout)
        with progress_bar(len(items), "uploading") as bar:
            sent = [0]

            def progress(done: int, total: int) -> None:
                bar.update(done - sent[0])
                sent[0] = done

            began = time.perf_counter()
            gs.upload(items, progress)
        held = gs.download()
        verify(items, held)
        typer.echo(f"the vehicle holds exactly the mission: {len(items)} items, uploaded in "
                   f"{time.perf_counter() - began:.2f} s and read back")
        if start or monitor:
            gs.start()
            typer.echo("mission started")
        if monitor:
            surfacings = sum(1 for it in items[1:] if it.command == 16 and it.alt == 0)
            target = record or (mission if mission.is_dir() else mission.parent) / "telemetry.mcap"
            with progress_bar(surfacings, "surfacings") as bar:
                shown = [0]

                def on_progress(done: int, text: str) -> None:
                    bar.update(done - shown[0])
                    shown[0] = done

                last = follow(gs, surfacings, target, on_progress)
            typer.echo(f"vehicle: {last}")
            typer.echo(f"  telemetry recorded to {target}")
    finally:
        gs.close()


@app.command()
@user_errors
def review(
    path: Annotated[Path, typer.Argument(help="A .rrd recording or an output folder holding one.")],
) -> None:
    """Open a recording in the Rerun viewer, or print the command that opens it elsewhere."""
    from .record.review import open_or_explain

    typer.echo(open_or_explain(path))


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
    from .errors import OptionError
    from .experiment.paper import run

    if repeats < 1:
        raise OptionError("--repeats must be at least 1")
    run(out, repeats=repeats, log=typer.echo)
    typer.echo(f"wrote {out}/report.md, results.json and four figures")


def main() -> None:
    app(prog_name="glidermission")


if __name__ == "__main__":
    sys.exit(main())
