"""The native grid-map file: written by another library, read by ours, and back."""

from __future__ import annotations

import netCDF4
import numpy as np
import pytest
from conftest import invoke, kept, make_grid, write_grid_nc

from glidermission.errors import InputFileError
from glidermission.ocean import read_grid, write_grid


def test_minimal_file_written_by_netcdf4_reads_back(tmp_path):
    rng = np.random.default_rng(0)
    u, v = rng.normal(size=(2, 4, 6))
    u[1, 2] = np.nan
    depth = rng.uniform(-10, 100, (4, 6))
    grid = read_grid(write_grid_nc(tmp_path / "g.nc", u, v, depth, cell=500.0))
    assert grid.shape == (4, 6) and grid.cell_size_m == 500.0
    assert grid.u.dtype == np.float32  # half the memory of float64, far finer than any product's currents
    np.testing.assert_array_equal(grid.u, u.astype(np.float32))  # the nearest float32 of each
    np.testing.assert_array_equal(grid.depth, depth)
    assert not grid.water[1, 2]  # NaN current is land
    np.testing.assert_array_equal(grid.water[~np.isnan(u)], (depth > 0)[~np.isnan(u)])


def test_package_writer_follows_the_layout(tmp_path):
    rng = np.random.default_rng(1)
    g = make_grid(rng.normal(size=(3, 5)), rng.normal(size=(3, 5)), rng.uniform(1, 9, (3, 5)), cell=250.0)
    write_grid(g, tmp_path / "out.nc")
    with netCDF4.Dataset(tmp_path / "out.nc") as ds:
        assert ds["u"].dimensions == ("y", "x")
        assert ds.cell_size_m == 250.0
        np.testing.assert_allclose(ds["x"][:], np.arange(5) * 250.0)
        np.testing.assert_allclose(ds["v"][:], g.v)
    assert not list(tmp_path.glob("*.part"))


def test_spacing_must_agree_with_cell_size(tmp_path):
    path = write_grid_nc(tmp_path / "g.nc", np.zeros((2, 2)), np.zeros((2, 2)), np.ones((2, 2)), cell=1000.0)
    with netCDF4.Dataset(path, "a") as ds:
        ds.cell_size_m = 900.0
    with pytest.raises(InputFileError, match="disagrees"):
        read_grid(path)


def test_wrong_dims_are_refused(tmp_path):
    path = tmp_path / "t.nc"
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("x", 3)
        ds.createDimension("y", 2)
        ds.createVariable("x", "f8", ("x",))[:] = [0, 1, 2]
        ds.createVariable("y", "f8", ("y",))[:] = [0, 1]
        for name in ("u", "v", "depth"):
            ds.createVariable(name, "f8", ("x", "y"))[:] = np.ones((3, 2))
    with pytest.raises(InputFileError, match="dims"):
        read_grid(path)


def test_a_plan_on_a_grid_file_keeps_that_very_file_and_a_changed_grid_is_written_anew(tmp_path):
    """A plan folder's grid.nc is the grid-map file planned on, byte for byte (with an attribute only its author
    wrote), where the plan changed nothing in it; rescaled currents are written as they were planned on."""
    rng = np.random.default_rng(3)
    u, v = rng.normal(0.0, 0.1, size=(2, 12, 16))
    source = write_grid_nc(tmp_path / "mine.nc", u, v, np.full((12, 16), 200.0), attrs={"history": "by hand"})
    common = ("--grid", source, "--start-cell", "1,1", "--goal-cell", "14,10", "--speed", "0.5", "--formats", "json")
    ran = invoke("plan", *common, "--out", tmp_path / "kept")
    assert ran.returncode == 0, ran.stderr
    assert (tmp_path / "kept" / "grid.nc").read_bytes() == source.read_bytes()
    ran = invoke("plan", *common, "--current-ratio", "0.5", "--out", tmp_path / "scaled")
    assert ran.returncode == 0, ran.stderr
    u, v = kept(u), kept(v)  # as read
    k = 0.5 * 0.5 / np.hypot(u, v).max()
    with netCDF4.Dataset(tmp_path / "scaled" / "grid.nc") as ds:
        assert not hasattr(ds, "history")
        assert ds["u"].dtype == np.float32
        np.testing.assert_array_equal(ds["u"][:], kept(u * k))  # kept as float32 again
        np.testing.assert_array_equal(ds["v"][:], kept(v * k))


def test_a_grid_whose_file_changed_after_reading_is_written_as_it_was_read(tmp_path):
    """The file rewritten after the grid was read: the grid written is the one read (the file is not copied); nor
    is it copied by a grid sent to another process (pickled), which holds copies of what was read."""
    import pickle
    import time

    rng = np.random.default_rng(4)
    first, second = rng.normal(0.0, 0.1, size=(2, 5, 6)).astype(np.float32)  # as a map keeps currents
    path = write_grid_nc(tmp_path / "g.nc", first, first, np.ones((5, 6)))
    grid = read_grid(path)
    time.sleep(0.05)  # beyond the file system's time stamp granularity
    write_grid_nc(path, second, second, np.ones((5, 6)))
    write_grid(grid, tmp_path / "read.nc")
    with netCDF4.Dataset(tmp_path / "read.nc") as ds:
        np.testing.assert_array_equal(ds["u"][:], first)
    again = read_grid(path)
    assert pickle.loads(pickle.dumps(again)).origin is None
    write_grid(pickle.loads(pickle.dumps(again)), tmp_path / "sent.nc")
    with netCDF4.Dataset(tmp_path / "sent.nc") as ds:
        np.testing.assert_array_equal(ds["u"][:], second)
        assert ds.title == "glidermission grid map"  # encoded, not the file netCDF4 wrote (which has no title)
