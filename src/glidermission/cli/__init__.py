"""The `glidermission` command: parses options, calls a use case, prints, sets exit codes. Each command module
registers its commands on the one typer app (cli/app.py) when imported here."""

from __future__ import annotations

import importlib

from ..interrupts import interrupted
from .app import app

for _module in ("plan_commands", "fly_commands"):  # registered in the order --help lists them
    importlib.import_module(f"{__name__}.{_module}")


def main() -> None:
    """The typer app; its own answer to a Ctrl-C while it parses the options is an exit 130 with nothing said."""
    try:
        app(prog_name="glidermission")
    except SystemExit as done:
        if done.code == 130:
            interrupted()
        raise
