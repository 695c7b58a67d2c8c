"""A bathymetry finer or coarser than the cells, read a block of rows at a time and placed as PROJ places each
sample: checked against every sample projected by pyproj in the test, and against the window held whole."""

from __future__ import annotations

import tracemalloc

import netCDF4
import numpy as np
import pyproj
import pytest
from layouts import gebco

from glidermission.ocean import bathymetry as bathymetry_module
from glidermission.ocean.bathymetry import open_bathymetry
from glidermission.ocean.geo import Projection, aeqd_crs
from glidermission.ocean.regrid import grid_frame, regrid_depth

BBOX = (-28.0, 60.5, -20.0, 63.5)  # far north and wide: PROJ's aeqd bends the lon/lat lines across the cells


def _speckled(lat, lon):
    """Depths that differ from sample to sample (so a cell's shallowest tells which samples it took), land in the
    north-west corner."""
    noise = np.modf(np.sin(lat * 12.9898 + lon * 78.233) * 43758.5453)[0]
    depth = 2500.0 + 1500.0 * noise
    return np.where((lat > 62.8) & (lon < -26.5), -50.0 + 0 * noise, depth)


def _samples(path, bathy):
    """The window's samples as netCDF4 reads them (depth positive down, NaN for none)."""
    with netCDF4.Dataset(path) as ds:
        lat, lon = ds["lat"][:].data, ds["lon"][:].data
        rows = np.nonzero((lat > bathy.lat[0] - 1e-9) & (lat < bathy.lat[-1] + 1e-9))[0]
        cols = np.nonzero((lon > bathy.lon[0] - 1e-9) & (lon < bathy.lon[-1] + 1e-9))[0]
        z = ds["elevation"][rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1]
    return lat[rows], lon[cols], -np.ma.filled(z.astype(float), np.nan)


def _expected(frame, lat, lon, depth):
    """Every sample projected by pyproj, each cell its shallowest; a cell with none the shallowest of the four
    samples around its centre (land, or no value, as -inf)."""
    fwd = pyproj.Transformer.from_crs("EPSG:4326", frame.projection.crs, always_xy=True)
    lo2, la2 = np.meshgrid(lon, lat)
    px, py = fwd.transform(lo2, la2)
    col = np.floor((px - frame.x[0] + frame.cell / 2) / frame.cell).astype(int)
    row = np.floor((py - frame.y[0] + frame.cell / 2) / frame.cell).astype(int)
    ny, nx = frame.lat.shape
    inside = (col >= 0) & (col < nx) & (row >= 0) & (row < ny)
    want = np.full(ny * nx, np.inf)
    np.minimum.at(want, row[inside] * nx + col[inside], np.where(np.isfinite(depth), depth, -np.inf)[inside])
    want = want.reshape(ny, nx)
    empty = np.isposinf(want)
    i = np.clip(np.searchsorted(lat, frame.lat[empty]) - 1, 0, lat.size - 2)
    j = np.clip(np.searchsorted(lon, frame.lon[empty]) - 1, 0, lon.size - 2)
    corners = np.stack([depth[i + a, j + b] for a in (0, 1) for b in (0, 1)])
    want[empty] = np.where(np.isfinite(corners), corners, -np.inf).min(axis=0)
    out = (frame.lat[empty] < lat[0]) | (frame.lat[empty] > lat[-1]) | (frame.lon[empty] < lon[0]) | (
        frame.lon[empty] > lon[-1])
    want[np.nonzero(empty)[0][out], np.nonzero(empty)[1][out]] = np.nan
    want[~np.isfinite(want)] = np.nan
    return want, empty


@pytest.mark.parametrize(("arcsec", "cell"), [(15.0, 1000.0), (120.0, 1000.0)])
def test_blocks_place_every_sample_where_proj_does(tmp_path, monkeypatch, arcsec, cell):
    """GEBCO's 15" (about 14 samples a cell) and a 2' file (most cells hold none and take their corners), read in
    blocks of 20 rows: the depths are exactly those of every sample projected by pyproj."""
    path = gebco(tmp_path / "gebco.nc", _speckled, lat=(60.0, 64.0), lon=(-29.0, -19.0), arcsec=arcsec)
    frame = grid_frame(BBOX, cell, Projection(aeqd_crs(BBOX)))
    bathy = open_bathymetry(path, frame.extent)
    monkeypatch.setattr(bathymetry_module, "BLOCK_SAMPLES", 20 * bathy.lon.size)
    assert bathy.lat.size > 3 * 20  # several blocks
    got = regrid_depth(frame, bathy)
    want, empty = _expected(frame, *_samples(path, bathy))
    np.testing.assert_array_equal(got, want)
    assert (got < 0).any() and (got > 1000).any()  # land and sea both placed
    assert (empty.mean() < 0.01) if arcsec == 15.0 else (empty.mean() > 0.5)  # which rule placed the cells


def test_a_fine_bathymetry_is_never_held_whole(tmp_path, monkeypatch):
    """At most 1/50 of the window is read at once: the placement's peak allocation stays well under the
    window's own size as floats (it held the window whole, twice, before)."""
    path = gebco(tmp_path / "gebco.nc", _speckled, lat=(60.0, 64.0), lon=(-29.0, -19.0), arcsec=15.0)
    frame = grid_frame(BBOX, 4000.0, Projection(aeqd_crs(BBOX)))
    bathy = open_bathymetry(path, frame.extent)
    monkeypatch.setattr(bathymetry_module, "BLOCK_SAMPLES", bathy.lat.size * bathy.lon.size // 50)
    window_bytes = bathy.lat.size * bathy.lon.size * 8
    tracemalloc.start()
    try:
        regrid_depth(frame, bathy)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    cells_bytes = frame.lat.size * 8 * 3  # the depths, their shallowest so far and a mask
    assert window_bytes > 10 * cells_bytes
    assert peak - cells_bytes < window_bytes / 3, (peak, window_bytes)
