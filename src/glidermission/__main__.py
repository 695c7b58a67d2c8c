"""`glidermission` and `python -m glidermission`: the command line, with a Ctrl-C while its commands are still
being imported (or parsed) answered as anywhere else: one line and exit 130."""

import contextlib
import os
import sys


def run() -> None:
    """The console script."""
    try:
        from .cli import main

        main()
    except KeyboardInterrupt:
        from .interrupts import interrupted

        interrupted()
        _leave(130)
    except SystemExit as done:
        if done.code == 130:
            _leave(130)
        raise


def _leave(code: int) -> None:
    """Exit now, everything already closed by the `finally`s on the way out: CPython marks a Ctrl-C that went
    through an eval() or exec() of a string (a dataclass or a namedtuple being made as a module loads) as never
    handled, and would end the process by SIGINT whatever it was told."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):
            stream.flush()
    os._exit(code)


if __name__ == "__main__":
    run()
