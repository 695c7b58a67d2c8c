"""What a long run is doing, on stderr: at once on a terminal; in a pipe or a log once a stage has lasted LONG_S,
and every stage after it. A quick run, or one that fails at once, prints its results or its one error line alone."""

from __future__ import annotations

import sys
import threading

LONG_S = 10.0


class _Stages:
    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.timer: threading.Timer | None = None
        self.long = False

    def say(self, text: str) -> None:
        with self.lock:
            self._cancel()
            if self.long or sys.stderr.isatty():
                _write(text)
                return
            self.timer = threading.Timer(LONG_S, self._late, (text,))
            self.timer.daemon = True
            self.timer.start()

    def _late(self, text: str) -> None:
        with self.lock:
            if self.timer is None:
                return  # ended while this one waited for the lock
            self.timer = None
            self.long = True
            _write(f"{text} ({LONG_S:.0f} s so far)")

    def end(self) -> None:
        with self.lock:
            self._cancel()
            self.long = False

    def _cancel(self) -> None:
        if self.timer is not None:
            self.timer.cancel()
            self.timer = None


def _write(text: str) -> None:
    sys.stderr.write(f"… {text}\n")
    sys.stderr.flush()


_STAGES = _Stages()


def stage(text: str) -> None:
    """A stage has begun."""
    _STAGES.say(text)


def end_stages() -> None:
    """The command is done (or about to say why not): no stage line after this."""
    _STAGES.end()
