"""The typer app, its examples and what every command shares: one-line errors, progress, stages."""

from __future__ import annotations

import contextlib
import functools
import signal
import sys
from collections.abc import Callable, Iterator
from types import SimpleNamespace
from typing import Annotated, Any, Optional

import typer

from ..errors import GlidermissionError
from ..interrupts import interrupted, listen, pressed
from ..stages import end_stages

app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, no_args_is_help=True, rich_markup_mode=None,
                  context_settings={"max_content_width": 110},
                  help="Plan time-optimal glider missions through real currents and bathymetry.")
Opt = Optional
Given = dict[tuple[str, str], Any]


def echo(lines: list[str]) -> None:
    """Print a presenter's lines."""
    for line in lines:
        typer.echo(line)


def user_errors(command: Callable[..., Any]) -> Callable[..., Any]:
    """Print a GlidermissionError on one line and exit 2 (1 when the mission is infeasible); never a traceback."""

    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        listen()
        try:
            done = command(*args, **kwargs)
            end_stages()
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # all is written: a late Ctrl-C changes nothing
            return done
        except BaseException as exc:  # what Ctrl-C ended (whatever failed after it) is one line, as a broken pipe is
            end_stages()
            if isinstance(exc, GlidermissionError) and not pressed():
                typer.echo(f"error: {exc}", err=True)
                raise typer.Exit(getattr(exc, "exit_code", 2)) from None
            if not (pressed() or isinstance(exc, (KeyboardInterrupt, BrokenPipeError))):
                raise  # typer's own Exit, or a bug: as it is
            interrupted(*() if pressed() else ["interrupted: the output's reader went away"])
            raise typer.Exit(130) from None

    return wrapper


def progress_bar(length: int, label: str) -> Any:
    """A progress bar on a terminal; nothing on a pipe or in a log (they get the results alone)."""
    if sys.stderr.isatty():
        return typer.progressbar(length=length, label=label, file=sys.stderr, show_eta=True)
    return contextlib.nullcontext(SimpleNamespace(update=lambda n: None))


@contextlib.contextmanager
def fraction_bar(label: str) -> Iterator[Callable[[float], None]]:
    """A progress bar fed with the fraction done (0..1), full when the run is."""
    with progress_bar(1000, label) as bar:
        shown = [0]

        def progress(fraction: float) -> None:
            step = int(1000 * min(fraction, 1.0)) - shown[0]
            if step > 0:
                bar.update(step)
                shown[0] += step

        yield progress
        progress(1.0)


def tenths(label: str) -> Callable[[int, int], None]:
    """Progress as a line every tenth of the work, on stderr, also into logs and pipes (long cluster runs)."""
    shown = [0]

    def progress(done: int, total: int) -> None:
        if done == total or done * 10 // total > shown[0]:
            shown[0] = done * 10 // total
            typer.echo(f"… {label} {done}/{total}", err=True)

    return progress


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


