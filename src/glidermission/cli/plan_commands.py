"""`plan` and `grid`."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Annotated

import typer

from ..files import check_file, check_folder
from .app import (
    PLAN_EXAMPLES,
    Given,
    Opt,
    app,
    stage,
    user_errors,
)
from .options import ENVIRONMENT, OUTPUT, PLANNER, ROUTE, VEHICLE, with_options
from .present import plural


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


