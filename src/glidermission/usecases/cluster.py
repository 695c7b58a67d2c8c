"""The dask.distributed side of an ensemble: a cluster (local or given), data on every worker, and tasks that
survive a worker dying: its tasks, its finished but unfetched results and sometimes the data they need are run
and scattered again elsewhere (the scheduler's retries cover only the first)."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..errors import OptionError, PlanningError

RESUBMITS = 3  # a task whose result died with its worker before it was fetched is run again, this often
SENDS = 4  # data for every worker is sent this often, at most, while a send meets a worker that has just died


def open_client(scheduler: str | None, workers: int | None):
    """A client of the cluster at `scheduler`, else of a local cluster of `workers` processes (default: one per
    core); the local cluster is returned too, for closing."""
    from distributed import Client, LocalCluster

    if scheduler:
        return _remote(scheduler), None
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    return Client(cluster, set_as_default=False), cluster


CONNECT_S = 10.0  # for a scheduler to answer as one, and then to have a worker
CONNECTING = "glidermission-connect"  # the thread that tries, which may outlive a refusal by CONNECT_S


def _remote(scheduler: str):
    """A client of the scheduler, or one line saying why not: a malformed address, nothing there, something that
    says nothing (distributed would wait for ever) or garbage, or a scheduler without workers."""
    import threading

    from distributed import Client
    from distributed.comm.addressing import parse_address

    try:
        parse_address(scheduler)
    except ValueError as exc:
        raise OptionError(f"--scheduler {scheduler}: not an address ({exc}); give tcp://HOST:PORT") from None
    got: list[Any] = []

    def connect() -> None:
        try:
            client = Client(scheduler, timeout=CONNECT_S, set_as_default=False)  # never dask's default: one still
            # trying here after the error would otherwise take every later dask computation in the process
            client.wait_for_workers(1, timeout=CONNECT_S)
            got.append(client)
        except BaseException as exc:  # whatever a peer that is not a scheduler makes distributed raise
            got.append(exc)

    thread = threading.Thread(target=connect, daemon=True, name=CONNECTING)
    thread.start()
    thread.join(2 * CONNECT_S + 1.0)
    if not got:
        raise OptionError(f"--scheduler {scheduler}: no answer as a dask scheduler in {2 * CONNECT_S + 1:.0f} s; is "
                          "it a dask scheduler's address?")
    if isinstance(got[0], BaseException):
        exc = got[0]
        why = "it has no worker" if isinstance(exc, TimeoutError) and "worker" in str(exc).lower() else \
            f"cannot use it ({type(exc).__name__}: {str(exc)[:120]})"
        raise OptionError(f"--scheduler {scheduler}: {why}; is the scheduler running, with workers?")
    return got[0]


@dataclass(frozen=True)
class Item:
    """In a task's arguments: shared item i (a member's grid, a route), as it is on the cluster when the task is
    submitted."""

    index: int


class Shared:
    """Data on every worker (an ensemble's grids, the routes tried through them), scattered again from here when a
    dead worker took the last copy."""

    def __init__(self, client: Any, items: list[Any]):
        self.client = client
        self.items: list[Any] = list(items)
        self.futures = self._scatter(self.items)

    def add(self, item: Any) -> Item:
        self.items.append(item)
        self.futures.append(self._scatter(item))
        return Item(len(self.items) - 1)

    def refresh(self) -> None:
        for i, fut in enumerate(self.futures):
            if fut.status != "finished":
                self.futures[i] = self._scatter(self.items[i])

    def _scatter(self, data: Any) -> Any:
        """To every worker; a worker that has just died can still be listed for a moment, and sending to it fails
        (a timeout, a closed connection): then again, to those left."""
        for attempt in range(SENDS):
            try:
                return self.client.scatter(data, broadcast=True)
            except OSError as exc:  # TimeoutError among them
                if attempt == SENDS - 1:
                    raise PlanningError(f"the ensemble's data could not be sent to the cluster's workers ({exc}); "
                                        "check them") from None
                time.sleep(1.0)

    def submit(self, task: tuple) -> Any:
        args = [self.futures[a.index] if isinstance(a, Item) else a for a in task]
        return self.client.submit(*args, retries=3, pure=False)


def run_tasks(shared: Shared, tasks: list[tuple], progress: Callable[[int, int], None] | None = None) -> list[Any]:
    """Run every task (function, *arguments, an Item standing for shared data) and return the results in order."""
    from distributed import as_completed

    futures = {shared.submit(task): n for n, task in enumerate(tasks)}
    tries = dict.fromkeys(range(len(tasks)), 0)
    out: dict[int, Any] = {}
    pending = as_completed(futures, loop=shared.client.loop, timeout=TASK_S)
    try:
        return _collect(shared, tasks, futures, tries, out, pending, progress)
    except TimeoutError:
        raise PlanningError(f"no ensemble task finished in {TASK_S / 60:.0f} minutes; the cluster's workers are gone "
                            "or stuck: check them") from None


TASK_S = 1800.0  # the longest a cluster may go without finishing a task


def _collect(shared, tasks, futures, tries, out, pending, progress) -> list[Any]:
    from distributed.client import FutureCancelledError

    for f in pending:
        n = futures.pop(f)
        try:
            out[n] = f.result()
        except (FutureCancelledError, OSError) as exc:
            tries[n] += 1
            if tries[n] > RESUBMITS:
                raise PlanningError(f"ensemble task {n} was lost {tries[n]} times with its workers ({exc}); "
                                    "check the cluster's workers") from None
            shared.refresh()
            again = shared.submit(tasks[n])
            futures[again] = n
            pending.add(again)
            continue
        if progress is not None:
            progress(len(out), len(tasks))
    return [out[n] for n in range(len(tasks))]
