"""plan.rrd written by a second process that loads the Rerun SDK while the plan is being made.

Rerun and pyarrow (with the pandas pyarrow pulls in) take half a second to load, as long as planning the demo;
loaded side by side with the planning, on a second core, they add almost nothing to `plan`.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any


def _load() -> None:
    import pyarrow
    import rerun  # noqa: F401
    import rerun.blueprint  # noqa: F401

    from . import plan_rrd  # noqa: F401

    pyarrow.array([0.0])  # the first conversion loads pyarrow's pandas shim


def _ready() -> bool:
    return True


class RrdWorker:
    """One process, started at once (spawned: safe whatever threads the caller runs), that writes plan.rrd."""

    def __init__(self) -> None:
        self.pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"), initializer=_load)
        self.started = self.pool.submit(_ready)

    def write_plan(self, grid: Any, cell_path: Any, mission: Any, path: Path) -> None:
        from .plan_rrd import write_plan_rrd

        self.pool.submit(write_plan_rrd, grid, cell_path, mission, Path(path)).result()

    def close(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)
