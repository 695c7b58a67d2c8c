"""The typer app, its examples and what every command shares: one-line errors, progress, stages."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from typing import Annotated, Any, Optional

import typer

from ..errors import GlidermissionError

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


