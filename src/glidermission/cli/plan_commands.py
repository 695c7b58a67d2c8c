"""`plan`, `grid`, `export`, `review`, `ensemble` and `experiment paper`: making plans and reading them."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..stages import stage
from ..usecases.flags import ENSEMBLE, ENVIRONMENT, EXPORT, GRID, OUTPUT, PLAN_EXAMPLES, PLANNER, ROUTE, VEHICLE
from .app import Given, Opt, app, echo, tenths, user_errors
from .options import with_options

MissionArg = Annotated[Opt[Path], typer.Argument(help="Mission TOML file (default: the bundled demo).")]
PlanDirArg = Annotated[Path, typer.Argument(help="A plan folder written by 'glidermission plan'.")]


@app.command(epilog=PLAN_EXAMPLES)
@user_errors
@with_options(ENVIRONMENT, ROUTE, VEHICLE, PLANNER, OUTPUT)
def plan(mission: MissionArg = None, *, given: Given) -> None:
    """Plan a time-optimal mission and write it into the output folder."""
    from ..usecases.planning import plan_folder
    from ..usecases.spec import mission_spec
    from ..usecases.summary import plan_lines

    folder = plan_folder(mission_spec(mission, given), progress=stage)
    echo(plan_lines(folder.package, folder.written, folder.skipped))
    if not folder.package.path.feasible:
        raise typer.Exit(1)


@app.command("grid")
@user_errors
@with_options(GRID)
def grid_command(out: Annotated[Path, typer.Option(help="Grid-map file to write.")] = Path("grid.nc"), *,
                 given: Given) -> None:
    """Bring currents and bathymetry onto a metric grid and write the grid-map file."""
    from ..ocean.build import write_grid_file
    from ..usecases.spec import MissionSpec, resolve
    from ..usecases.summary import grid_lines

    echo(grid_lines(write_grid_file(resolve(MissionSpec(), given).environment, out), out))


@app.command("export")
@user_errors
@with_options(EXPORT)
def export_command(plan_dir: PlanDirArg, *, given: Given) -> None:
    """Write more formats from an existing plan folder, without planning again."""
    from ..usecases.planning import export_folder

    folder = export_folder(plan_dir, given, progress=stage)
    echo([f"  wrote {target}" for target in folder.written] + [f"  not written: {note}" for note in folder.skipped])


@app.command()
@user_errors
def review(path: Annotated[Path, typer.Argument(help="A .rrd recording or an output folder holding one.")]) -> None:
    """Open a recording in the Rerun viewer, or print the command that opens it elsewhere."""
    from ..record.review import open_or_explain

    typer.echo(open_or_explain(path))


@app.command()
@user_errors
@with_options(ENSEMBLE, ENVIRONMENT, ROUTE, VEHICLE, PLANNER, OUTPUT)
def ensemble(mission: MissionArg = None, *, given: Given) -> None:
    """Plan one mission over every member of an ensemble (and every departure of a window) on dask.distributed."""
    from ..usecases.ensemble import ensemble_specs, run_ensemble, write_ensemble
    from ..usecases.summary import ensemble_lines

    spec, members = ensemble_specs(mission, given)
    result = run_ensemble(spec, members, tenths("planned"))
    echo(ensemble_lines(result, write_ensemble(spec, result, spec.output.dir)))


experiment_app = typer.Typer(help="Reproduce published experiments.", no_args_is_help=True)
app.add_typer(experiment_app, name="experiment")


@experiment_app.command("paper")
@user_errors
def experiment_paper(
    out: Annotated[Path, typer.Option(help="Folder for report.md, results.json and the figures.")] = Path("experiment"),
    repeats: Annotated[int, typer.Option(help="Repetitions of each planning-time measurement.")] = 5,
) -> None:
    """The paper's ten maps: planning time, three current modes, Table 1 and the 71x158 waypoints."""
    from ..experiment.paper import run

    run(out, repeats=repeats, log=typer.echo)
    typer.echo(f"wrote {out}/report.md, results.json and four figures")
