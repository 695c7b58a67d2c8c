"""The seabed under a plan, from the ETOPO5 file itself (read with netCDF4 and pyproj, not the package)."""

from __future__ import annotations

import netCDF4
import numpy as np


def etopo5_seabed(etopo5, grid_file):
    """The seabed of a grid's cells from the ETOPO5 file itself, by the documented rule: the shallowest sample
    inside a cell, else the shallowest of the four samples around its centre (land: heights ≥ 0)."""
    from pyproj import Proj

    with netCDF4.Dataset(etopo5) as ds:
        lat = ds["ETOPO05_Y"][:].astype(float)
        lon = ds["ETOPO05_X"][:].astype(float)
        depth = -np.ma.filled(ds["ROSE"][:].astype(float), np.nan)
    with netCDF4.Dataset(grid_file) as ds:
        x, y = ds["x"][:], ds["y"][:]
        clat, clon = ds["lat"][:], ds["lon"][:] % 360.0
        proj = Proj(ds.crs)
    cell = float(x[1] - x[0])
    la2, lo2 = np.meshgrid(lat, lon, indexing="ij")
    px, py = proj(lo2, la2)
    cx = np.floor((px - x[0]) / cell + 0.5).astype(int)
    cy = np.floor((py - y[0]) / cell + 0.5).astype(int)
    seabed = np.full((y.size, x.size), np.inf)
    inside = (cx >= 0) & (cx < x.size) & (cy >= 0) & (cy < y.size)
    np.minimum.at(seabed, (cy[inside], cx[inside]), depth[inside])
    empty = np.isinf(seabed)
    i = np.searchsorted(lat, clat[empty]) - 1
    j = np.searchsorted(lon, clon[empty]) - 1
    seabed[empty] = np.minimum.reduce([depth[i, j], depth[i + 1, j], depth[i, j + 1], depth[i + 1, j + 1]])
    return seabed, (float(x[0]), float(y[0]), cell)


def depth_under(seabed, frame, xs, ys):
    """The shallowest seabed of every cell whose closed square holds each point (edges see both sides)."""
    x0, y0, cell = frame
    best = np.full(np.shape(xs), np.inf)
    for ox in (-1e-6, 1e-6):
        for oy in (-1e-6, 1e-6):
            cx = np.clip(np.floor((np.asarray(xs) - x0) / cell + 0.5 + ox).astype(int), 0, seabed.shape[1] - 1)
            cy = np.clip(np.floor((np.asarray(ys) - y0) / cell + 0.5 + oy).astype(int), 0, seabed.shape[0] - 1)
            best = np.minimum(best, seabed[cy, cx])
    return best
