"""The native grid-map file: written by another library, read by ours, and back."""

from __future__ import annotations

import netCDF4
import numpy as np
import pytest
from conftest import make_grid, write_grid_nc

from glidermission.errors import InputFileError
from glidermission.ocean import read_grid, write_grid


def test_minimal_file_written_by_netcdf4_reads_back(tmp_path):
    rng = np.random.default_rng(0)
    u, v = rng.normal(size=(2, 4, 6))
    u[1, 2] = np.nan
    depth = rng.uniform(-10, 100, (4, 6))
    grid = read_grid(write_grid_nc(tmp_path / "g.nc", u, v, depth, cell=500.0))
    assert grid.shape == (4, 6) and grid.cell_size_m == 500.0
    np.testing.assert_array_equal(grid.u, u)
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
