"""Ctrl-C that is not lost: Python raises KeyboardInterrupt wherever the main thread is, and where that is inside
a C library's callback (numba loading a compiled kernel) the exception is printed and dropped, or comes out as
another error of the library's. The press is remembered, so that the command can tell what ended it, and the
last step before anything is committed asks again."""

from __future__ import annotations

import contextlib
import os
import signal
import sys
from typing import Any

_pressed: list[bool] = [False]
_said: list[bool] = [False]  # the one line of an interruption is out
_written: list[str] = []  # what was committed whole before the Ctrl-C came


def _on_sigint(signum: int, frame: Any) -> None:
    _pressed[0] = True
    raise KeyboardInterrupt


def _unraisable(info: Any, default: Any = sys.unraisablehook) -> None:
    if not (_pressed[0] and issubclass(info.exc_type, KeyboardInterrupt)):  # a dropped Ctrl-C is not news
        default(info)


def listen() -> None:
    """Ctrl-C raises KeyboardInterrupt and is remembered (also in a command started in the background, where the
    shell had it ignored)."""
    _written.clear()
    _said[0] = False
    signal.signal(signal.SIGINT, _on_sigint)
    if sys.unraisablehook is not _unraisable:
        sys.unraisablehook = _unraisable


def pressed() -> bool:
    """Ctrl-C came: whatever failed since, it was the cause."""
    return _pressed[0]


def checkpoint() -> None:
    """Raise KeyboardInterrupt if Ctrl-C was pressed, even where its first exception was dropped."""
    if _pressed[0]:
        raise KeyboardInterrupt


def wrote(path: object) -> None:
    """A folder or file committed whole: an interruption after it says so, not that nothing was written."""
    _written.append(str(path))


def interrupted(line: str | None = None) -> None:
    """The one line of an exit 130 (said once, whoever asks again on the way out), whatever else arrives meanwhile:
    a second Ctrl-C, or stdout closed under us."""
    if _said[0]:
        return
    _said[0] = True
    if line is None:
        line = (f"interrupted; {' and '.join(_written)} written in full before it" if _written else
                "interrupted; nothing was written")
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with contextlib.suppress(OSError, ValueError):
        sys.stderr.write(line + "\n")
        sys.stderr.flush()
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # so that the flush at exit cannot fail
