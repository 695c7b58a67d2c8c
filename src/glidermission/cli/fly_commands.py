"""`simulate`, `vehicle` and `upload`: flying a plan, simulated or over MAVLink."""

from __future__ import annotations

import contextlib
import signal
from pathlib import Path
from typing import Annotated

import typer

from ..files import check_folder
from .app import (
    SIMULATE_EXAMPLES,
    UPLOAD_EXAMPLES,
    VEHICLE_EXAMPLES,
    Given,
    Opt,
    _interrupt,
    app,
    progress_bar,
    user_errors,
)
from .options import ENVIRONMENT, VEHICLE, with_options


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
    from ..ocean.spec import TruthSpec
    from ..usecases.sim_spec import ReplanSpec, SimRequest
    from ..usecases.simulation import default_folder, run_simulation, write_simulation
    from ..usecases.spec import parse_depths
    from .present import simulation_lines

    if plan_dir is None and replay is None:
        raise OptionError("give a plan folder (PLAN_DIR) or --replay sim.json")
    if out is not None:
        check_folder(out)
    depths = parse_depths(truth_depths) if truth_depths else ()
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
    shown = UploadPresenter(typer.echo, lambda total: progress_bar(total, "uploading"))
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
        shown.close_bar()
        signal.signal(signal.SIGTERM, previous)
    for line in shown.finished(flown, request.telemetry):
        typer.echo(line)
    if flown.failed:
        typer.echo(f"the mission failed: {flown.last_word}", err=True)
        raise typer.Exit(1)


