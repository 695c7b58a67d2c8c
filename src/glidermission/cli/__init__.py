"""The `glidermission` command: parses options, calls a use case, prints, sets exit codes.

Each command module registers its commands on the one typer app (cli/app.py) when imported here.
"""

from __future__ import annotations

import importlib
import os
import sys

from .app import app

for _module in ("plan_commands", "fly_commands", "other_commands"):  # registered in the order --help lists them
    importlib.import_module(f"{__name__}.{_module}")

__all__ = ["app", "main"]


QUICK_EXIT = ("plan",)  # every file committed and flushed when the command returns; nothing left for atexit


def main() -> None:
    """The console script. After `plan` the process leaves without the interpreter's teardown: unloading numba's
    LLVM takes 0.15-0.25 s, a sixth of the everyday command, and `plan` has nothing left to finish by then."""
    try:
        app(prog_name="glidermission")
        code: int | str | None = 0
    except SystemExit as exc:
        code = exc.code
    if len(sys.argv) > 1 and sys.argv[1] in QUICK_EXIT and (code is None or isinstance(code, int)):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code or 0)
    sys.exit(code)

