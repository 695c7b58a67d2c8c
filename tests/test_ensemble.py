"""Ensembles on dask.distributed: a real scheduler and two workers started here, every member checked against an
independent Dijkstra, the local default giving the same numbers, a worker killed mid-run and one frozen."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import linkkit
import netCDF4
import numpy as np
import oracle
import pytest
from conftest import random_field, run_cli

SPEED = 0.4
MEMBERS = 6
DASK = str(Path(sys.executable).with_name("dask"))


def cluster(workers: int, nanny: bool = True):
    """`dask scheduler` and `dask worker` processes on 127.0.0.1; (address, worker processes, all processes).
    Without a nanny a worker is its own process: killing it kills the worker (and the scheduler sees its
    connection drop at once)."""
    port = linkkit.free_port()
    address = f"tcp://127.0.0.1:{port}"
    scheduler = subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    started = [subprocess.Popen([DASK, "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
                                 "--name", f"w{i}", *([] if nanny else ["--no-nanny"])],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
               for i in range(workers)]
    from distributed import Client

    deadline = time.monotonic() + 90
    while True:
        try:
            with Client(address, timeout=5) as client:
                client.wait_for_workers(workers, timeout=60)
            break
        except (OSError, TimeoutError):
            import dask

            dask.config.config.pop("scheduler", None)  # the failed client made itself the default
            if time.monotonic() > deadline:
                raise
            time.sleep(0.5)
    return address, started, [scheduler, *started]


def stop(processes) -> None:
    """The test's own cluster, stopped without waiting for dask's graceful close (seconds per process): each
    process with what it started (a nanny's worker), as a group."""
    for p in processes:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(p.pid, signal.SIGKILL)
    for p in processes:
        p.wait(timeout=20)


@pytest.fixture(scope="module")
def dask_cluster():
    address, _, processes = cluster(2)
    yield address
    stop(processes)


@pytest.fixture(scope="module")
def ensemble_file(tmp_path_factory):
    """A grid-map file with a member dimension: six current fields on the same sea, the last one a wall."""
    rng = np.random.default_rng(8)
    ny, nx = 16, 24
    _, _, depth = random_field(rng, ny, nx, 1.0, SPEED, 0.05)
    depth[3, 2] = depth[12, 21] = 800.0
    us, vs = [], []
    for _ in range(MEMBERS - 1):
        u, v, _ = random_field(rng, ny, nx, 1.2, SPEED, 0.0)
        us.append(u)
        vs.append(v)
    wall = np.zeros((ny, nx))
    wall[:, 10:13] = -3.0 * SPEED  # no way east through this one
    us.append(wall)
    vs.append(np.zeros((ny, nx)))
    path = tmp_path_factory.mktemp("ens") / "ensemble.nc"
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("member", MEMBERS)
        ds.createDimension("y", ny)
        ds.createDimension("x", nx)
        ds.createVariable("x", "f8", ("x",))[:] = np.arange(nx) * 1000.0
        ds.createVariable("y", "f8", ("y",))[:] = np.arange(ny) * 1000.0
        ds.createVariable("u", "f8", ("member", "y", "x"))[:] = np.array(us)
        ds.createVariable("v", "f8", ("member", "y", "x"))[:] = np.array(vs)
        ds.createVariable("depth", "f8", ("y", "x"))[:] = depth
        ds.cell_size_m = 1000.0
    return path, np.array(us), np.array(vs), depth


ARGS = ["--start-cell", "2,3", "--goal-cell", "21,12", "--speed", str(SPEED), "--formats", "json", "--neighbours", "8",
        "--refine", "off"]  # the graph's own optimum, as the independent Dijkstra finds it


def read(out: Path) -> dict:
    return json.loads((out / "ensemble.json").read_text())


@pytest.fixture(scope="module")
def remote(dask_cluster, ensemble_file, tmp_path_factory):
    path, *_ = ensemble_file
    out = tmp_path_factory.mktemp("remote") / "o"
    result = run_cli("ensemble", "--grid", path, *ARGS, "--scheduler", dask_cluster, "--out", out)
    assert result.returncode == 0, result.stderr
    return out


def test_every_member_on_two_workers_matches_an_independent_dijkstra(remote, ensemble_file, dask_cluster):
    from distributed import Client

    path, us, vs, depth = ensemble_file
    doc = read(remote)
    tmp_path = remote.parent
    rows = doc["results"]
    assert len(rows) == MEMBERS and doc["members"] == [f"member-{i}" for i in range(MEMBERS)]
    for row in rows:
        best = oracle.solve(us[row["member"]], vs[row["member"]], depth, SPEED, 1000.0, (2, 3), (21, 12))
        if np.isfinite(best):
            assert row["feasible"] and row["travel_time_s"] == pytest.approx(best, rel=1e-9)
        else:
            assert not row["feasible"] and row["note"]  # reported, not fatal
    assert not rows[-1]["feasible"]  # the wall
    with Client(dask_cluster, timeout=10) as client:
        workers = set(client.scheduler_info()["workers"])
    # planned on the cluster's workers, not in the command's process; which worker takes which member is the
    # scheduler's choice (on a busy machine one of them may take all six)
    assert len(workers) == 2 and {r["worker"] for r in rows} <= workers
    s = doc["summary"]
    times = sorted(r["travel_time_s"] for r in rows if r["feasible"])
    assert s["p50_s"] == pytest.approx(float(np.percentile(times, 50)))
    assert s["feasible_share"] == pytest.approx(len(times) / MEMBERS)
    # the most robust route arrives in the most members, and among those has the earliest worst arrival
    candidates = doc["robust"]["candidates"]
    most = max(c["arrives_in"] for c in candidates)
    assert doc["robust"]["arrives_in"] == most >= 1
    assert doc["robust"]["worst_arrival_s"] == min(c["worst_arrival_s"] for c in candidates if c["arrives_in"] == most)
    assert (tmp_path / "o" / "robust" / "plan.json").exists()
    assert (tmp_path / "o" / "ensemble.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_local_default_gives_the_same_numbers(remote, ensemble_file, tmp_path):
    path, *_ = ensemble_file
    local = run_cli("ensemble", "--grid", path, *ARGS, "--workers", "2", "--out", tmp_path / "l")
    assert local.returncode == 0, local.stderr
    a, b = read(remote), read(tmp_path / "l")
    assert [r["travel_time_s"] for r in a["results"]] == [r["travel_time_s"] for r in b["results"]]
    assert a["robust"]["member"] == b["robust"]["member"]


def test_a_worker_killed_mid_run_loses_no_result(ensemble_file, tmp_path):
    from distributed import Client

    from glidermission.usecases.ensemble import EnsembleSpec, run_ensemble
    from glidermission.usecases.spec import Endpoint, MissionSpec, resolve

    path, us, vs, depth = ensemble_file
    address, workers, processes = cluster(2, nanny=False)
    try:
        spec = resolve(MissionSpec(), {("environment", "grid"): path, ("route", "start"): Endpoint(cell=(2, 3)),
                                       ("route", "goal"): Endpoint(cell=(21, 12)), ("vehicle", "speed_mps"): SPEED,
                                       ("planner", "neighbours"): 8, ("planner", "refine"): False})
        killed = []

        def progress(done: int, total: int) -> None:
            if not killed:
                workers[0].kill()  # one worker dies as soon as the first result is in
                killed.append(done)

        with Client(address, timeout=10) as client:
            result = run_ensemble(spec, EnsembleSpec(), progress, client=client)
    finally:
        stop(processes)
    assert killed and len(result.runs) == MEMBERS
    for run in result.runs:
        best = oracle.solve(us[run.member], vs[run.member], depth, SPEED, 1000.0, (2, 3), (21, 12))
        assert (run.travel_time_s is None and not np.isfinite(best)) or \
            run.travel_time_s == pytest.approx(best, rel=1e-9)


def test_a_frozen_worker_holds_the_ensemble_only_until_the_scheduler_drops_it(ensemble_file, monkeypatch):
    """A worker that stops answering (SIGSTOP: its connections stay open) while the scheduler still lists it: the
    grids' first send, to every listed worker, fails when the scheduler drops it for its silence (its worker-ttl,
    short here), and is made again to the worker left, which plans every member."""
    from distributed import Client

    from glidermission.usecases.ensemble import EnsembleSpec, run_ensemble
    from glidermission.usecases.spec import Endpoint, MissionSpec, resolve

    path, us, vs, depth = ensemble_file
    monkeypatch.setenv("DASK_DISTRIBUTED__SCHEDULER__WORKER_TTL", "10s")  # the scheduler's, a process started here
    address, workers, processes = cluster(2, nanny=False)
    try:
        spec = resolve(MissionSpec(), {("environment", "grid"): path, ("route", "start"): Endpoint(cell=(2, 3)),
                                       ("route", "goal"): Endpoint(cell=(21, 12)), ("vehicle", "speed_mps"): SPEED,
                                       ("planner", "neighbours"): 8, ("planner", "refine"): False})
        with Client(address, timeout=10) as client:
            frozen = next(a for a, w in client.scheduler_info()["workers"].items() if w["name"] == "w0")
            os.kill(workers[0].pid, signal.SIGSTOP)
            result = run_ensemble(spec, EnsembleSpec(), None, client=client)
            listed = list(client.scheduler_info()["workers"])
    finally:
        stop(processes)
    assert frozen not in listed and len(listed) == 1
    assert len(result.runs) == MEMBERS and {run.worker for run in result.runs} == set(listed)
    for run in result.runs:
        best = oracle.solve(us[run.member], vs[run.member], depth, SPEED, 1000.0, (2, 3), (21, 12))
        assert (run.travel_time_s is None and not np.isfinite(best)) or \
            run.travel_time_s == pytest.approx(best, rel=1e-9)


def test_no_ensemble_is_one_line(tmp_path):
    from conftest import write_grid_nc

    grid = write_grid_nc(tmp_path / "g.nc", np.zeros((4, 4)), np.zeros((4, 4)), np.full((4, 4), 100.0))
    result = run_cli("ensemble", "--grid", grid, "--start-cell", "0,0", "--goal-cell", "3,3", "--perturb", "3",
                     "--out", tmp_path / "o")
    assert result.returncode == 2 and "--current-noise" in result.stderr and not (tmp_path / "o").exists()


@pytest.mark.parametrize("peer, said", [("silent", "no answer as a dask scheduler"), ("garbage", "cannot use it"),
                                        ("none", "cannot use it")])
def test_a_scheduler_that_is_not_one_is_one_line(monkeypatch, peer, said):
    """A server that accepts and says nothing (distributed alone would wait for ever), one that answers garbage,
    and nothing at all: OptionError in one line, in bounded time."""
    import socket
    import threading

    from glidermission.errors import OptionError
    from glidermission.usecases import cluster as clusters

    monkeypatch.setattr(clusters, "CONNECT_S", 1.0)
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    port = server.getsockname()[1]
    held = []

    def serve() -> None:
        server.listen(4)
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            held.append(conn)
            if peer == "garbage":
                conn.sendall(b"HTTP/1.1 200 OK\r\n\r\n" + b"\xff" * 64)

    if peer == "none":
        server.close()
    else:
        threading.Thread(target=serve, daemon=True).start()
    began = time.monotonic()
    with pytest.raises(OptionError) as refused:
        clusters.open_client(f"tcp://127.0.0.1:{port}", None)
    assert said in str(refused.value) and "\n" not in str(refused.value) and time.monotonic() - began < 10
    server.close()
    for conn in held:
        conn.close()
    from distributed import default_client

    deadline = time.monotonic() + 10  # the connecting thread gives up in a few seconds: it leaves no default behind
    while any(t.name == clusters.CONNECTING for t in threading.enumerate()) and time.monotonic() < deadline:
        time.sleep(0.05)
    with pytest.raises(ValueError):
        default_client()  # else every later dask computation in the process (xarray writing NetCDF) would ask it
