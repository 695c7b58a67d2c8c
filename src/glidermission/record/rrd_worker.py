"""plan.rrd written by a second process that loads the Rerun SDK while the plan is being made.

Rerun and pyarrow (with the pandas pyarrow pulls in) take half a second to load, as long as planning the demo;
loaded side by side with the planning, on a second core, they add little to `plan`. The process writes one
recording and leaves at once (its file is flushed and closed by then), without the SDK's slow teardown.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any


def _warm_up() -> None:
    """Everything the SDK does once per process (its runtime, the blueprint, each archetype's first conversion),
    done on a throwaway recording while the plan is still being made."""
    import numpy as np
    import rerun as rr

    from .plan_rrd import blueprint
    from .rrd_scene import Frame

    rec = rr.RecordingStream("glidermission-warm-up")
    rec.save(os.devnull, default_blueprint=blueprint(Frame(0.0, 0.0, 1.0), 5.0, np.zeros(2), np.zeros(2)))
    xy, xyz = np.zeros((1, 2)), np.zeros((3, 3))
    for name, archetype in (
            ("image", rr.Image(np.zeros((2, 2, 3), dtype=np.uint8))), ("move", rr.Transform3D(translation=[0, 0, 0])),
            ("arrows", rr.Arrows2D(origins=xy, vectors=xy)), ("lines", rr.LineStrips2D([xy])),
            ("points", rr.Points2D(xy, labels=["x"], show_labels=True)), ("strips", rr.LineStrips3D([xyz])),
            ("mesh", rr.Mesh3D(vertex_positions=xyz, triangle_indices=[[0, 1, 2]], vertex_normals=xyz,
                               vertex_colors=np.zeros((3, 3), dtype=np.uint8))),
            ("cloud", rr.Points3D(xyz)), ("geo", rr.GeoLineStrings(lat_lon=[xy])),
            ("spots", rr.GeoPoints(lat_lon=xy, class_ids=[0])), ("context", rr.AnnotationContext([(0, "x")])),
            ("series", rr.SeriesLines(names="x"))):
        rec.log(name, archetype, static=True)
    rec.send_columns("series", indexes=[rr.TimeColumn("mission_time", duration=[0.0]),
                                        rr.TimeColumn("cycle", sequence=[0])],
                     columns=rr.Scalars.columns(scalars=[0.0]))
    rec.disconnect()


def _serve(connection: Any) -> None:
    code = 1
    try:
        from .plan_rrd import write_plan_rrd

        _warm_up()
        grid, cell_path, mission, path, zones = connection.recv()
        write_plan_rrd(grid, cell_path, mission, path, zones)
        connection.send(None)
        code = 0
    except (EOFError, BrokenPipeError):  # the planner stopped (failed, or was interrupted): nobody to tell
        pass
    except BaseException as exc:  # told to the planner, which raises it
        with contextlib.suppress(OSError):
            connection.send(f"{type(exc).__name__}: {exc}")
    finally:
        connection.close()
    sys.exit(code)


@contextlib.contextmanager
def _deaf_to_ctrl_c() -> Iterator[None]:
    """SIGINT ignored while a child is started, which keeps it ignored (else a Ctrl-C gives the child's traceback
    besides the planner's one line)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


class RrdWorker:
    """One process, started at once (spawned: safe whatever threads the caller runs), that writes plan.rrd."""

    def __init__(self) -> None:
        context = multiprocessing.get_context("spawn")
        self.connection, theirs = context.Pipe()
        self.process = context.Process(target=_serve, args=(theirs,), daemon=True)
        with _deaf_to_ctrl_c():  # Ctrl-C reaches the whole terminal's group: the planner alone answers it
            self.process.start()
        theirs.close()
        self.asked = False

    def write_plan(self, grid: Any, cell_path: Any, mission: Any, path: Path, zones: tuple = ()) -> Callable[[], None]:
        """Start writing plan.rrd there; returns how to wait for it (the other files are written meanwhile)."""
        self.connection.send((grid, cell_path, mission, Path(path), zones))
        self.asked = True

        def wait() -> None:
            try:
                failure = self.connection.recv()
            except EOFError:
                failure = f"the recording process ended with status {self.process.exitcode}"
            if failure is not None:
                raise RuntimeError(f"writing {Path(path).name} failed: {failure}")

        return wait

    def close(self, failed: bool = False) -> None:
        """Wait for the recording asked for; one never asked for, or whose plan failed or was interrupted, is not
        waited for."""
        self.connection.close()
        if failed or not self.asked:
            self.process.kill()  # still loading the SDK, with nothing written: an error is said at once
        self.process.join(timeout=10)
        if self.process.is_alive():
            self.process.kill()
