"""The `glidermission` command: parses options, calls the pipeline, prints, sets exit codes."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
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


@app.command()
@user_errors
def plan(
    mission: Annotated[Opt[Path], typer.Argument(help="Mission TOML file (default: the bundled demo).")] = None,
    grid: Annotated[Opt[Path], typer.Option(help="Grid-map NetCDF file (see DESIGN.md).")] = None,
    start_cell: Annotated[Opt[str], typer.Option(help="Start cell X,Y (0-based column,row).")] = None,
    goal_cell: Annotated[Opt[str], typer.Option(help="Goal cell X,Y (0-based column,row).")] = None,
    speed: Annotated[Opt[float], typer.Option(help="Vehicle still-water speed Vg, m/s.")] = None,
    algorithm: Annotated[Opt[str], typer.Option(help="astar | neural | astar-distance.")] = None,
    current_ratio: Annotated[Opt[str], typer.Option(
        help="Rescale currents to max|Vc| = R·Vg; or strong (2.5), middle (1.5), weak (0.5).")] = None,
    neural_gamma: Annotated[Opt[float], typer.Option(help="Neural grid γ (weight exp(-γ·t)).")] = None,
    neural_beta: Annotated[Opt[float], typer.Option(help="Neural grid β of g, in (0, 1].")] = None,
    neural_v: Annotated[Opt[float], typer.Option(help="Neural grid external input v (>= 1).")] = None,
    out: Annotated[Opt[Path], typer.Option(help="Output folder (default: out).")] = None,
    formats: Annotated[Opt[str], typer.Option(help="Comma-separated outputs to write (default: all).")] = None,
) -> None:
    """Plan a time-optimal path and write plan.json into the output folder."""
    from . import pipeline
    from .settings import Endpoint, Settings, load_mission, parse_cell, parse_current_ratio, parse_formats

    base = load_mission(mission) if mission is not None else Settings()
    settings = base.override(
        grid=grid,
        start=None if start_cell is None else Endpoint(cell=parse_cell(start_cell, "--start-cell")),
        goal=None if goal_cell is None else Endpoint(cell=parse_cell(goal_cell, "--goal-cell")),
        speed_mps=speed, algorithm=algorithm,
        current_ratio=None if current_ratio is None else parse_current_ratio(current_ratio),
        neural_gamma=neural_gamma, neural_beta=neural_beta, neural_v=neural_v, out=out,
        formats=None if formats is None else parse_formats(formats),
    )
    result = pipeline.plan(settings)
    written = pipeline.write_outputs(result, settings.out)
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
    for target in written:
        typer.echo(f"  wrote {target}")


def main() -> None:
    app(prog_name="glidermission")


if __name__ == "__main__":
    sys.exit(main())
