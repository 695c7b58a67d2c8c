"""A series read from a file lives in a scratch file mapped into memory: resident only where a search needs it.

What is resident is the kernel's own account of the mapping (/proc/self/smaps), not anything the project reports.
"""

from __future__ import annotations

import pickle
import shutil
import sys
import tempfile

import netCDF4
import numpy as np
import pytest
from conftest import invoke, one_line
from forecasts import SPEED, earliest_arrival, moving_jet, packed, write_series_file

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


def test_a_series_the_scratch_disk_cannot_hold_is_refused_before_it_is_read(tmp_path):
    """From the file's declared dimensions: one line, exit 2, nothing written. The file itself is small: its
    chunks were never written (netCDF4 allocates them on write)."""
    cells = 200 * 200
    snapshots = 4 * shutil.disk_usage(tempfile.gettempdir()).free // (4 * cells)  # 4x room: other tests free some
    path = tmp_path / "huge.nc"
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("time", snapshots)
        ds.createDimension("y", 200)
        ds.createDimension("x", 200)
        ds.createVariable("x", "f8", ("x",))[:] = np.arange(200) * 1000.0
        ds.createVariable("y", "f8", ("y",))[:] = np.arange(200) * 1000.0
        t = ds.createVariable("time", "f8", ("time",), chunksizes=(4096,))
        t.units = "hours since 2020-01-01 00:00:00"
        for name in ("u", "v"):
            ds.createVariable(name, "i2", ("time", "y", "x"), chunksizes=(1, 200, 200))
        ds.createVariable("depth", "f8", ("y", "x"))[:] = 100.0
    assert path.stat().st_size < 50e6
    ran = invoke("plan", "--grid", path, "--time-varying", "--start-cell", "5,5", "--goal-cell", "50,50",
                 "--out", tmp_path / "out")
    said = one_line(ran)
    assert f"{snapshots} snapshots of 40,000 cells need" in said and "of scratch space in" in said
    assert "TMPDIR" in said and not (tmp_path / "out").exists()


def write_packed(path, counts, attrs=None):
    """A series grid-map file of int16 counts (u, v = counts[0], counts[1]) of 0.2 mm/s, -32768 for no current,
    hourly, 100 m deep, written by netCDF4 as the layout says (with `attrs` on u and v)."""
    _, nt, ny, nx = counts.shape
    with netCDF4.Dataset(path, "w") as ds:
        for name, size in (("time", nt), ("y", ny), ("x", nx)):
            ds.createDimension(name, size)
        ds.createVariable("x", "f8", ("x",))[:] = np.arange(nx) * 1000.0
        ds.createVariable("y", "f8", ("y",))[:] = np.arange(ny) * 1000.0
        t = ds.createVariable("time", "f8", ("time",))
        t[:] = np.arange(float(nt))
        t.units = "hours since 2020-01-01 00:00:00"
        for k, name in enumerate(("u", "v")):
            var = ds.createVariable(name, "i2", ("time", "y", "x"), fill_value=-32768)
            var.scale_factor = 2e-4
            for key, value in (attrs or {}).items():
                setattr(var, key, value)
            var.set_auto_maskandscale(False)
            var[:] = counts[k]
        ds.createVariable("depth", "f8", ("y", "x"))[:] = 100.0
    return path


@pytest.mark.parametrize("masked", [False, True])
def test_a_series_packed_as_kept_reads_as_its_counts(tmp_path, masked):
    """int16 counts of 0.2 mm/s with -32768 for no current, written by netCDF4 as the layout says, come back as
    exactly those counts; a valid_max that masks some of them sends the file through the float path, which honours
    it (the counts above it become no current)."""
    rng = np.random.default_rng(5)
    counts = rng.integers(-20000, 20000, size=(2, 4, 6, 7), dtype=np.int16)
    counts[0, 1, 2, 3] = counts[1, 2, 0, 0] = -32768
    path = write_packed(tmp_path / "packed.nc", counts, {"valid_max": np.int16(15000)} if masked else {})
    series = read_grid(path).series
    want = counts.copy()
    if masked:
        want[want > 15000] = -32768
    assert np.array_equal(series.u, want[0]) and np.array_equal(series.v, want[1])


def test_a_series_strongest_current_is_the_one_netcdf4_decodes(tmp_path):
    """The strongest current over the water, from every snapshot: netCDF4's own decoding of the packed counts
    (scale_factor, _FillValue masked) gives it independently. The counts reach ±32767 in water (u² + v² near the
    int32 limit) and no current (-32768) in another snapshot's cell, which is land."""
    rng = np.random.default_rng(8)
    counts = rng.integers(-30000, 30000, size=(2, 5, 6, 7), dtype=np.int16)
    counts[:, 3, 4, 2] = (32767, -32767)  # the strongest, in the fourth snapshot
    counts[:, 1, 0, 0] = -32768  # no current in one snapshot: land
    counts[:, 2, 5, 6] = 32767 // 2
    path = write_packed(tmp_path / "packed.nc", counts)
    with netCDF4.Dataset(path) as ds:
        u, v = ds["u"][:], ds["v"][:]  # masked where there is no current, scaled
    speed = np.ma.sqrt(u * u + v * v)
    land = np.ma.getmaskarray(speed).any(axis=0)
    want = float(speed[:, ~land].max())
    grid = read_grid(path)
    assert not grid.water[0, 0] and land.sum() == 1
    assert grid.max_current == pytest.approx(want, rel=1e-12)
    assert want == pytest.approx(np.hypot(32767, 32767) * 2e-4, rel=1e-12)


def test_a_plan_over_a_whole_series_keeps_its_file_and_over_a_window_writes_the_window(tmp_path):
    """Planned over every snapshot, the plan folder's grid.nc is the series file itself; from a later start, the
    snapshots from the one before it on, packed as kept."""
    path, (u, v, _, times) = series_file(tmp_path, snapshots=8, ny=20, nx=30)
    common = ("--grid", path, "--time-varying", "--start-cell", "2,10", "--goal-cell", "9,10", "--speed", str(SPEED),
              "--formats", "json")
    ran = invoke("plan", *common, "--out", tmp_path / "whole")
    assert ran.returncode == 0, ran.stderr
    assert (tmp_path / "whole" / "grid.nc").read_bytes() == path.read_bytes()
    ran = invoke("plan", *common, "--start-time", "2020-01-01T00:35:00Z", "--out", tmp_path / "later")
    assert ran.returncode == 0, ran.stderr
    with netCDF4.Dataset(tmp_path / "later" / "grid.nc") as ds:
        assert ds.dimensions["time"].size == 5  # from 00:30 on
        np.testing.assert_allclose(ds["time"][:] - ds["time"][0], times[3:] - times[3])
        np.testing.assert_allclose(ds["u"][:], packed(u[3:].astype(np.float32)), atol=1e-12)
