"""`simulate`, `vehicle` and `upload`: flying a plan, simulated or over MAVLink."""

from __future__ import annotations

import contextlib
import signal
from pathlib import Path
from typing import Annotated

import typer

from ..interrupts import interrupted
from ..usecases import flags
from .app import Given, Opt, app, echo, fraction_bar, progress_bar, user_errors
from .options import with_options


@app.command(epilog=flags.SIMULATE_EXAMPLES)
@user_errors
@with_options(flags.SIMULATE, flags.REPLAN, flags.TRUTH)
def simulate(plan_dir: Annotated[Opt[Path], typer.Argument(help="A plan folder (holding plan.json and its grid).")]
             = None, *, given: Given) -> None:
    """Fly a plan's commands through the currents (or other currents) and record the run."""
    from ..usecases.sim_spec import simulate_request
    from ..usecases.simulation import default_folder, run_simulation, write_simulation
    from ..usecases.summary import simulation_lines

    request = simulate_request(plan_dir, given)
    with fraction_bar("flying") as progress:
        sim = run_simulation(request, progress=progress)
    echo(simulation_lines(sim, write_simulation(sim, default_folder(sim))))
    if not sim.run.arrived:
        raise typer.Exit(1)


@app.command(epilog=flags.VEHICLE_EXAMPLES)
@user_errors
@with_options(flags.GLIDER, flags.SIGNING, flags.VEHICLE_ENVIRONMENT, flags.VEHICLE)
def vehicle(*, given: Given) -> None:
    """Run a simulated glider that speaks MAVLink 2 and flies the missions it is given."""
    import time

    from ..usecases.flying import glider_request, simulated_glider
    from ..usecases.summary import glider_line

    request = glider_request(given)
    glider = simulated_glider(request, echo=typer.echo)
    typer.echo(glider_line(request))
    signal.signal(signal.SIGTERM, lambda *_: glider.stop())  # finish the log on a plain kill too
    with contextlib.suppress(KeyboardInterrupt):
        glider.serve(until=None if request.duration_s is None else time.monotonic() + request.duration_s)
    if request.key:
        typer.echo(f"rejected {glider.rejected} unsigned or wrongly signed messages")


@app.command(epilog=flags.UPLOAD_EXAMPLES)
@user_errors
@with_options(flags.UPLOAD, flags.SIGNING)
def upload(mission: Annotated[Path, typer.Argument(help="A plan folder, mission.waypoints or mission.plan.")], *,
           given: Given) -> None:
    """Upload a mission over MAVLink, download it back and check it item by item."""
    from ..usecases.summary import UploadPresenter
    from ..usecases.upload import upload as send
    from ..usecases.upload import upload_request

    request = upload_request(mission, given)
    shown = UploadPresenter(typer.echo, lambda total: progress_bar(total, "uploading"))
    previous = signal.signal(signal.SIGTERM, signal.default_int_handler)  # a plain kill finishes the recording too
    try:
        flown = send(request, shown.events())
    except KeyboardInterrupt:
        interrupted(shown.interrupted(request.telemetry))
        raise typer.Exit(130) from None
    finally:
        shown.close_bar()
        signal.signal(signal.SIGTERM, previous)
    echo(shown.finished(flown, request.telemetry))
    if flown.failed:
        typer.echo(f"the mission failed: {flown.last_word}", err=True)
        raise typer.Exit(1)
