"""A series read from a file lives in a scratch file mapped into memory: resident only where a search needs it.

What is resident is the kernel's own account of the mapping (/proc/self/smaps), not anything the project reports.
"""

from __future__ import annotations

import pickle
import sys

import numpy as np
import pytest
from test_time_varying import SPEED, earliest_arrival, moving_jet, packed, write_series_file

from glidermission.ocean import read_grid
from glidermission.plan import PlannerSpec, astar, plan_path
from glidermission.plan.cellpath import step_times

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/smaps")


def resident_bytes(series) -> int:
    """Resident bytes of the mappings that hold the series' u and v."""
    low = min(series.u.ctypes.data, series.v.ctypes.data)
    high = max(series.u.ctypes.data + series.u.nbytes, series.v.ctypes.data + series.v.nbytes)
    total, inside, found = 0, False, False
    with open("/proc/self/smaps", encoding="ascii", errors="replace") as f:
        for line in f:
            head = line.split()
            if head and not head[0].endswith(":"):  # a mapping's first line: its address range
                begin, end = (int(a, 16) for a in head[0].split("-"))
                inside = begin < high and end > low
                found |= inside
            elif inside and head[0] == "Rss:":
                total += int(head[1]) * 1024
    assert found, "the series is not mapped"
    return total


def series_file(tmp_path, snapshots=96, ny=100, nx=160):
    rng = np.random.default_rng(41)
    u, v, depth = moving_jet(rng, ny, nx, snapshots, ratio=0.6)
    depth[:] = 500.0  # open water: the route's length alone sets how many snapshots the mission meets
    times = np.arange(snapshots) * 600.0  # every 10 minutes
    return write_series_file(tmp_path / "series.nc", u.astype(np.float32), v.astype(np.float32), depth, times), \
        (u, v, depth, times)


def test_a_series_is_resident_only_for_the_snapshots_the_search_front_reached(tmp_path):
    path, (u, v, depth, times) = series_file(tmp_path)
    grid = read_grid(path)
    total = grid.series.u.nbytes + grid.series.v.nbytes
    snapshot = total / len(times)
    assert grid.water.all()  # a pass over every snapshot (the water mask) gives their pages back
    assert resident_bytes(grid.series) <= 4 * 4096

    start, goal = (5, 50), (13, 50)  # 8 km: about 6 hours at 0.4 m/s, a third of the 16 h of snapshots
    spec = PlannerSpec("astar", neighbours=8, refine="off")
    found = astar.search(grid, start, goal, SPEED, spec)
    resident = resident_bytes(grid.series)
    travel = float(step_times(grid, found.cells, SPEED, 8).sum())
    want = earliest_arrival(packed(u.astype(np.float32)), packed(v.astype(np.float32)), depth, times, start, goal,
                            0.0, 8)
    assert travel == pytest.approx(want, rel=1e-9)
    met = int(np.searchsorted(times, want, side="right")) + 1  # the snapshots up to the arrival and the next
    assert met < len(times) / 2
    assert 0 < resident <= (met + 1) * snapshot, (resident / snapshot, met)

    planned = plan_path(grid, start, goal, SPEED, spec)  # the heuristic's and the FIFO check's passes give back
    assert planned.graph_time_s == pytest.approx(want, rel=1e-9)
    assert resident_bytes(grid.series) <= 4 * 4096


def test_a_series_travels_to_another_process_as_its_arrays(tmp_path):
    path, _ = series_file(tmp_path, snapshots=6, ny=20, nx=30)
    series = read_grid(path).series
    copy = pickle.loads(pickle.dumps(series))
    assert copy.store is None and np.array_equal(copy.u, series.u) and np.array_equal(copy.v, series.v)
    assert np.array_equal(copy.times_s, series.times_s)
