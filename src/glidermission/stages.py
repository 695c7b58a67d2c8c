"""What a long run is doing, on stderr: at once on a terminal; in a pipe or a log once a stage has lasted LONG_S,
again every EVERY_S it goes on, and every stage after it. A quick run, or one that fails at once, prints its
results or its one error line alone."""

from __future__ import annotations

import sys
import threading

LONG_S = 10.0
EVERY_S = 60.0


class _Stages:
    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.timer: threading.Timer | None = None
        self.long = False

    def say(self, text: str) -> None:
        with self.lock:
            self._cancel()
            if sys.stderr.isatty():
                _write(text)
            elif self.long:
                _write(text)
                self._arm(text, EVERY_S, EVERY_S)
            else:
                self._arm(text, LONG_S, LONG_S)

    def _arm(self, text: str, wait_s: float, so_far_s: float) -> None:
        self.timer = threading.Timer(wait_s, self._late, (text, so_far_s))
        self.timer.daemon = True
        self.timer.start()

    def _late(self, text: str, so_far_s: float) -> None:
        with self.lock:
            if self.timer is not threading.current_thread():
                return  # the run ended, or another stage began, while this one waited for the lock
            self.long = True
            _write(f"{text} ({so_far_s:.0f} s so far)")
            self._arm(text, EVERY_S, so_far_s + EVERY_S)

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
