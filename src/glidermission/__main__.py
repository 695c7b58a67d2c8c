"""`glidermission` and `python -m glidermission`: the command line, with a Ctrl-C while its commands are still
being imported (or parsed) answered as anywhere else: one line and exit 130."""

import atexit
import contextlib
import os
import sys


def run() -> None:
    """The console script."""
    from .interrupts import listen

    listen()  # from here on a Ctrl-C is remembered, even one that lands in a callback while the commands import
    try:
        from .cli import main

        main()
    except SystemExit as done:
        if done.code == 130:  # said already
            _leave(130)
        raise
    except BaseException as exc:  # a Ctrl-C, or whatever failed after one (it was the cause)
        from .interrupts import interrupted, pressed

        if not (isinstance(exc, KeyboardInterrupt) or pressed()):
            raise
        interrupted()
        _leave(130)


def _leave(code: int) -> None:
    """Exit with `code` after what a normal exit does (the atexit handlers, the streams flushed), only without the
    interpreter's last step: CPython marks a Ctrl-C that went through an eval() or exec() of a string (a dataclass
    or a namedtuple being made as a module loads) as never handled, and would then end the process by SIGINT
    whatever it was told. Only the console script's interrupt path comes here; `cli.main()` never does."""
    with contextlib.suppress(Exception):
        atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):
            stream.flush()
    os._exit(code)


if __name__ == "__main__":
    run()
