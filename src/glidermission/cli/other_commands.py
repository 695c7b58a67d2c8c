"""`export`, `review`, `ensemble` and `experiment paper`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..files import check_folder
from .app import (
    Given,
    Opt,
    app,
    stage,
    user_errors,
)
from .options import ENVIRONMENT, OUTPUT, PLANNER, ROUTE, VEHICLE, with_options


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


