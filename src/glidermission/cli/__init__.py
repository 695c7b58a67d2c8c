"""The `glidermission` command: parses options, calls a use case, prints, sets exit codes.

Each command module registers its commands on the one typer app (cli/app.py) when imported here.
"""

from __future__ import annotations

import importlib

from .app import app

for _module in ("plan_commands", "fly_commands"):  # registered in the order --help lists them
    importlib.import_module(f"{__name__}.{_module}")

__all__ = ["app", "main"]


def main() -> None:
    """The console script."""
    app(prog_name="glidermission")
