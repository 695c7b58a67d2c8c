"""`glidermission` and `python -m glidermission`: the command line, with a Ctrl-C while its commands are still
being imported (or parsed) answered as anywhere else: one line and exit 130."""

import gc
import sys


def run() -> None:
    """The console script."""
    from .interrupts import listen

    listen()  # from here on a Ctrl-C is remembered, even one that lands in a callback while the commands import
    try:
        _command()
    finally:
        # The command is done and its files are closed. The interpreter still runs the atexit handlers and frees
        # what is left as it exits, but its collector's passes over the 200 000 objects numba, rerun and pandas
        # made free nothing and cost a plan a third of a second or more: frozen, it passes them over.
        gc.freeze()


def _command() -> None:
    try:
        from .cli import main

        main()
    except SystemExit as done:
        if done.code == 130:  # said already
            _handled()
        raise
    except BaseException as exc:  # a Ctrl-C, or whatever failed after one (it was the cause)
        from .interrupts import interrupted, pressed

        if not (isinstance(exc, KeyboardInterrupt) or pressed()):
            raise
        interrupted()
        _handled()
        sys.exit(130)


def _handled() -> None:
    """Tell CPython the Ctrl-C was handled. A KeyboardInterrupt that leaves a string run by exec() (a dataclass or
    a namedtuple being made as a module loads) is remembered as never handled, and at exit the interpreter would
    kill itself by SIGINT whatever status it was given; running the next string forgets it, as it forgets an
    earlier one."""
    exec("pass")


if __name__ == "__main__":
    run()
