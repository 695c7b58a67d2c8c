"""From lat/lon products onto the mission's metric grid."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .fields import GeoField, bilinear, corner_min
from .geo import Projection, box_span
from .gridmap import check_size
from .select import Extent

EXACT_CELLS = 1_000_000  # above this the convergence is computed every few cells and spread between
SAMPLE_M = 16_000.0


@dataclass(frozen=True)
class GridFrame:
    """Cell centres of the metric grid and where they fall on the globe."""

    x: np.ndarray
    y: np.ndarray
    lat: np.ndarray
    lon: np.ndarray  # continuous from `extent.lon_base`
    cell: float
    extent: Extent
    projection: Projection

    @cached_property
    def rotation(self) -> tuple[np.ndarray, np.ndarray]:
        """cos and sin of the meridian convergence at each cell centre (see Projection.rotate_to_grid); on a large
        grid from every few cells (about SAMPLE_M apart), within geo.TOLERANCE_RAD."""
        if self.lat.size <= EXACT_CELLS:
            return self.projection.convergence(self.lon, self.lat)
        return self.projection.convergence_grid(self.lon, self.lat, round(SAMPLE_M / self.cell))


def grid_frame(bbox: tuple[float, float, float, float], cell: float, projection: Projection,
               budget: int | None = None) -> GridFrame:
    """The rectangle of cells that covers the box's projected outline."""
    w, s, e, n = bbox
    w, e = box_span(w, e)
    base = w - (360.0 - (e - w)) / 2.0
    t = np.linspace(0.0, 1.0, 201)
    ring_lon = np.concatenate([w + (e - w) * t, np.full_like(t, e), e - (e - w) * t, np.full_like(t, w)])
    ring_lat = np.concatenate([np.full_like(t, s), s + (n - s) * t, np.full_like(t, n), n - (n - s) * t])
    px, py = projection.forward(ring_lon, ring_lat)
    cols = max(1, math.ceil((px.max() - px.min()) / cell))
    rows = max(1, math.ceil((py.max() - py.min()) / cell))
    check_size(cols, rows, what=f"the box at {cell:g} m cells", budget=budget)
    x = px.min() + cell * (np.arange(cols) + 0.5)
    y = py.min() + cell * (np.arange(rows) + 0.5)
    lon, lat = projection.inverse(*np.meshgrid(x, y))
    lon = (np.asarray(lon) - base) % 360.0 + base
    lat = np.asarray(lat)
    extent = Extent(south=float(lat.min()), north=float(lat.max()), west=float(lon.min()), east=float(lon.max()),
                    lon_base=base)
    return GridFrame(x=x, y=y, lat=lat, lon=lon, cell=cell, extent=extent, projection=projection)


def regrid_filled(frame: GridFrame, share: GeoField) -> np.ndarray:
    """The cells whose currents depend on a filled sample (coastal.original_share regridded like the currents:
    below 1 where a corner with weight was filled)."""
    value = bilinear(share.lat, share.lon, share.values[0], frame.lat, frame.lon)
    return np.isfinite(value) & (value < 1.0 - 1e-9)


def regrid_currents(frame: GridFrame, currents: GeoField) -> tuple[np.ndarray, np.ndarray]:
    """Bilinear east/north currents at the cell centres, rotated into the grid's x/y axes.

    The rotation is worked out once per frame: a forecast's hundreds of snapshots then cost two compiled passes
    and a few array operations each.
    """
    east = bilinear(currents.lat, currents.lon, currents.values[0], frame.lat, frame.lon)
    north = bilinear(currents.lat, currents.lon, currents.values[1], frame.lat, frame.lon)
    c, s = frame.rotation
    return east * c - north * s, east * s + north * c


def regrid_depth(frame: GridFrame, bathymetry: GeoField, rows_per_block: int = 256) -> np.ndarray:
    """Shallowest source sample inside each cell; a cell holding any land sample is land.

    Cells that no sample falls in (bathymetry coarser than the grid) take the shallowest of the four
    samples around their centre, which is just as safe for dives.
    """
    ny, nx = frame.lat.shape
    cell = frame.cell
    x0 = frame.x[0] - cell / 2
    y0 = frame.y[0] - cell / 2
    shallowest = np.full(ny * nx, np.inf)
    data = bathymetry.values[0]
    lon_row = bathymetry.lon
    for start in range(0, bathymetry.lat.size, rows_per_block):
        lat_block = bathymetry.lat[start:start + rows_per_block]
        lon2, lat2 = np.meshgrid(lon_row, lat_block)
        px, py = frame.projection.forward(lon2, lat2)
        col = np.floor((np.asarray(px) - x0) / cell).astype(np.int64)
        row = np.floor((np.asarray(py) - y0) / cell).astype(np.int64)
        inside = (col >= 0) & (col < nx) & (row >= 0) & (row < ny)
        values = data[start:start + rows_per_block]
        values = np.where(np.isfinite(values), values, -np.inf)[inside]
        np.minimum.at(shallowest, row[inside] * nx + col[inside], values)
    depth = shallowest.reshape(ny, nx)
    empty = np.isposinf(depth)
    if empty.any():
        depth[empty] = corner_min(bathymetry.lat, bathymetry.lon, data, frame.lat[empty], frame.lon[empty])
    depth[~np.isfinite(depth)] = np.nan
    return depth
