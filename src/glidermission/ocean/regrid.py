"""From lat/lon products onto the mission's metric grid."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .bathymetry import Bathymetry
from .fields import GeoField, bilinear, corner_min
from .geo import EXACT_POINTS, Projection, box_span
from .gridmap import check_size
from .select import Extent

SAMPLE_M = 16_000.0
LATTICE = 16  # bathymetry samples between those PROJ places exactly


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
        if self.lat.size <= EXACT_POINTS:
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
    lon, lat = projection.inverse_grid(x, y, base)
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


def regrid_depth(frame: GridFrame, bathymetry: Bathymetry) -> np.ndarray:
    """Shallowest source sample inside each cell; a cell holding any land sample is land. Read and placed a block
    of rows at a time.

    Cells that no sample falls in (bathymetry coarser than the grid) take the shallowest of the four
    samples around their centre, which is just as safe for dives.
    """
    ny, nx = frame.lat.shape
    shallowest = np.full(ny * nx, np.inf)
    for first, values in bathymetry.blocks():
        col, row = _cells_of(frame, bathymetry.lon, bathymetry.lat[first:first + len(values)])
        inside = (col >= 0) & (col < nx) & (row >= 0) & (row < ny)
        land_as_shallowest = np.where(np.isfinite(values), values, -np.inf)
        np.minimum.at(shallowest, row[inside] * nx + col[inside], land_as_shallowest[inside])
    depth = shallowest.reshape(ny, nx)
    empty = np.isposinf(depth)
    if empty.any():
        depth[empty] = _corner_mins(bathymetry, frame.lat[empty], frame.lon[empty])
    depth[~np.isfinite(depth)] = np.nan
    return depth


def _cells_of(frame: GridFrame, lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The column and row of the cell each sample of the window lat × lon falls in, as PROJ places it: projected
    on a lattice and spread, and exactly where the lattice's error could move a sample across a cell's side."""
    x0, y0 = frame.x[0] - frame.cell / 2, frame.y[0] - frame.cell / 2
    x, y, worst = frame.projection.forward_lattice(lon, lat, LATTICE)
    fx, fy = (x - x0) / frame.cell, (y - y0) / frame.cell
    band = (4.0 * worst + 1e-6 * frame.cell) / frame.cell  # four times the error found half-way between
    with np.errstate(invalid="ignore"):
        near = ~(np.abs(fx - np.round(fx)) >= band) | ~(np.abs(fy - np.round(fy)) >= band)
    if near.any():
        rows, cols = np.nonzero(near)
        ex, ey = frame.projection.forward(lon[cols], lat[rows])
        fx[near], fy[near] = (np.asarray(ex) - x0) / frame.cell, (np.asarray(ey) - y0) / frame.cell
    with np.errstate(invalid="ignore"):
        return np.floor(fx).astype(np.int64), np.floor(fy).astype(np.int64)


def _corner_mins(bathymetry: Bathymetry, lat: np.ndarray, lon: np.ndarray) -> np.ndarray:
    """`corner_min` at the points over the whole window, a block of rows at a time: each point is taken by the
    block whose rows bracket it as the whole window's would (blocks share a row); blocks with none are not read."""
    out = np.full(lat.shape, np.nan)
    for first, values in bathymetry.blocks(overlap=1, spanning=lat):
        rows = bathymetry.lat[first:first + len(values)]
        mine = (lat <= rows[-1]) & ((lat > rows[0]) | ((first == 0) & (lat >= rows[0])))
        if mine.any():
            out[mine] = corner_min(rows, bathymetry.lon, values, lat[mine], lon[mine])
    return out
