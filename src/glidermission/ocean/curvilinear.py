"""Currents on a curvilinear grid (2-D latitude and longitude, as NEMO and ROMS write them): the window over the box
is read, then brought onto a regular latitude/longitude grid at the product's own spacing, so that every later step
(the coastal fill, the regridding onto the mission's cells, a series) takes it as it takes any product.

The move is linear on the product's own cells, each cut into two triangles (in degrees, longitude scaled by the
cosine of the box's middle latitude); corners on land drop out and the others are re-weighted, as the regular
bilinear does.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from functools import cached_property, lru_cache
from pathlib import Path

import numpy as np
from numba import njit

from ..errors import InputFileError, OptionError
from .geo import lon_stretch, wrap_to
from .netcdf import is_lat, is_lon
from .select import Extent

MAX_POINTS = 25_000_000  # 1.2 GB of triangles' points and weights
PAD = 2  # product spacings kept around the box, so that interpolation at its edge has samples on both sides
EAST_NORTH = ("eastward", "northward", "surface_eastward", "surface_northward")


@dataclass(frozen=True)
class Curvilinear:
    """A variable's two horizontal dims (rows, columns) and the latitude/longitude of each of its points."""

    ydim: str
    xdim: str
    lat: np.ndarray  # [row, column]
    lon: np.ndarray

    def window(self, extent: Extent, path: Path) -> tuple[slice, slice]:
        """The rows and columns holding every point within PAD spacings of the box."""
        lon = wrap_to(self.lon, extent.lon_base)
        pad = PAD * self.spacing
        stretch = lon_stretch(max(abs(extent.south), abs(extent.north)))
        with np.errstate(invalid="ignore"):
            near = (self.lat >= extent.south - pad) & (self.lat <= extent.north + pad) & \
                (lon >= extent.west - pad * stretch) & (lon <= extent.east + pad * stretch)
        rows, cols = np.nonzero(near)
        if rows.size < 3 or rows.min() == rows.max() or cols.min() == cols.max():
            raise InputFileError(
                f"{path}: the box {extent.south:g}..{extent.north:g}°N, {extent.west:g}..{extent.east:g}°E is "
                f"outside the currents ({np.nanmin(self.lat):g}..{np.nanmax(self.lat):g}°N, "
                f"{np.nanmin(self.lon):g}..{np.nanmax(self.lon):g}°E, a curvilinear grid); move --bbox or use a "
                "file that covers it")
        return slice(int(rows.min()), int(rows.max()) + 1), slice(int(cols.min()), int(cols.max()) + 1)

    @cached_property
    def spacing(self) -> float:
        """The product's median distance between neighbouring points, in degrees of latitude (on a large grid, from
        every few rows and columns)."""
        sy, sx = (max(1, n // 64) for n in self.lat.shape)
        steps = []
        for k, lat, lon in ((1, self.lat[::sy], self.lon[::sy]), (0, self.lat[:, ::sx], self.lon[:, ::sx])):
            if lat.shape[k] > 1:
                dlon = (np.diff(lon, axis=k) + 180.0) % 360.0 - 180.0
                at = np.radians(lat[:, 1:] if k == 1 else lat[1:])
                steps.append(np.hypot(np.diff(lat, axis=k), dlon * np.cos(at)).ravel())
        found = np.concatenate(steps) if steps else np.array([])
        found = found[np.isfinite(found) & (found > 0)]
        return float(np.median(found)) if found.size else 1.0

    def where(self, rows: slice, cols: slice):
        """Where a bad value of the window is, in latitude and longitude."""
        lat, lon = self.lat[rows, cols], self.lon[rows, cols]
        return lambda at: f"latitude {float(lat[at[-2], at[-1]]):.4f}, longitude {float(lon[at[-2], at[-1]]):.4f}"


def find_curvilinear(ds, name: str) -> Curvilinear | None:
    """The 2-D latitude and longitude a variable lies on (those its `coordinates` attribute lists first), or None
    when its horizontal dims have latitude and longitude of their own (a regular product)."""
    var = ds[name]
    if var.ndim < 2:
        return None
    dims = var.dims[-2:]
    if all(d in ds.variables and ds[d].ndim == 1 and (is_lat(d, ds[d]) or is_lon(d, ds[d])) for d in dims):
        return None
    return _on(ds, dims, str(var.attrs.get("coordinates", "")).split())


def _on(ds, dims: tuple[str, ...], listed: list[str]) -> Curvilinear | None:
    """The 2-D latitude and longitude over `dims` (those in `listed` first)."""
    listed = [n for n in listed if n in ds.variables]
    lat = lon = None
    for n in listed + [n for n in ds.variables if n not in listed]:
        v = ds[n]
        if v.dims != dims or n.lower() in ("x", "y"):  # a 2-D x or y is metres far more often than degrees
            continue
        if lat is None and is_lat(n, v):
            lat = n
        elif lon is None and is_lon(n, v):
            lon = n
    if lat is None or lon is None:
        return None
    return Curvilinear(dims[0], dims[1], np.asarray(ds[lat].values, dtype=float),
                       np.asarray(ds[lon].values, dtype=float))


@dataclass(frozen=True)
class Staggered:
    """ROMS's u and v along its grid's axes on their own points, either side of the rho points: averaged onto
    those and turned east and north by the grid's `angle` (radians from east to the xi axis, at the rho points)."""

    rho: Curvilinear
    angle: np.ndarray

    def interior(self, rows: slice, cols: slice) -> tuple[slice, slice]:
        """The window's rho points that have a u point on each side and a v point above and below."""
        ny, nx = self.angle.shape
        return slice(max(rows.start, 1), min(rows.stop, ny - 1)), slice(max(cols.start, 1), min(cols.stop, nx - 1))

    def east_north(self, u: np.ndarray, v: np.ndarray, rows: slice, cols: slice) -> list[np.ndarray]:
        """From u over the rows and the columns either side, v over the rows either side and the columns."""
        along = 0.5 * (u[..., :-1] + u[..., 1:])
        across = 0.5 * (v[..., :-1, :] + v[..., 1:, :])
        c, s = np.cos(self.angle[rows, cols]), np.sin(self.angle[rows, cols])
        return [along * c - across * s, along * s + across * c]


@dataclass(frozen=True)
class CurvedWindow:
    """What to read of a velocity pair on a curvilinear grid: the points the values end on (ROMS's rho points for
    a staggered pair), their rows and columns over the box, and the staggered pair's averaging, if any."""

    grid: Curvilinear
    rows: slice
    cols: slice
    staggered: Staggered | None = None

    def indices(self, east: bool) -> tuple[np.ndarray, np.ndarray]:
        """The rows and columns to read of the eastward (u) or northward (v) velocity: a staggered u has one more
        column, a staggered v one more row, so that each rho point has one on each side."""
        wide = self.staggered is not None
        rows = np.arange(self.rows.start - (1 if wide and not east else 0), self.rows.stop)
        cols = np.arange(self.cols.start - (1 if wide and east else 0), self.cols.stop)
        return rows, cols

    def east_north(self, u: np.ndarray, v: np.ndarray) -> list[np.ndarray]:
        """The pair east and north at the window's points."""
        return [u, v] if self.staggered is None else self.staggered.east_north(u, v, self.rows, self.cols)

    def where(self):
        """Where a bad value of the window is, in latitude and longitude."""
        return self.grid.where(self.rows, self.cols)


def curved_window(ds, east: str, north: str, grid: Curvilinear, extent: Extent, named: bool, path: Path
                  ) -> CurvedWindow:
    """The window of the pair over the box: on their own points, or ROMS's rho points between a staggered pair;
    refused when they cannot be taken as east and north."""
    staggered = find_staggered(ds, east, north, path)
    if staggered is None:
        check_east_north(ds, east, north, named, path)
        return CurvedWindow(grid, *grid.window(extent, path))
    return CurvedWindow(staggered.rho, *staggered.interior(*staggered.rho.window(extent, path)), staggered)


def find_staggered(ds, east: str, north: str, path: Path) -> Staggered | None:
    """None when both velocities lie on the same points; else ROMS's staggered pair with its angle, or a refusal."""
    u, v = ds[east], ds[north]
    if u.dims[-2:] == v.dims[-2:]:
        return None
    angle = ds["angle"] if "angle" in ds.variables and ds["angle"].ndim == 2 else None
    rho = None if angle is None else _on(ds, angle.dims, [])
    ny, nx = (0, 0) if angle is None else angle.shape
    if rho is None or u.shape[-2:] != (ny, nx - 1) or v.shape[-2:] != (ny - 1, nx):
        raise InputFileError(f"{path}: '{east}' and '{north}' lie on different points ({', '.join(u.dims[-2:])} and "
                             f"{', '.join(v.dims[-2:])}: a staggered grid) without ROMS's 'angle' and rho points "
                             "between them; give a file with both at the same points, east and north (ROMS: "
                             "u_eastward, v_northward)")
    units = str(angle.attrs.get("units", "radians")).lower()
    values = np.asarray(angle.values, dtype=float)
    return Staggered(rho, np.radians(values) if units.startswith("deg") else values)


def check_east_north(ds, east: str, north: str, named: bool, path: Path) -> None:
    """On a curvilinear grid a velocity may run along the grid's own axes: take it as east/north only when its
    standard_name or name says so, or the user named the pair."""
    if named:
        return
    for name, word in ((east, "east"), (north, "north")):
        standard = str(ds[name].attrs.get("standard_name", ""))
        if standard.startswith(EAST_NORTH) or word in name.lower():
            continue
        raise InputFileError(f"{path}: '{name}' lies on a curvilinear grid, where a velocity may run along the "
                             f"grid's own axes rather than {word}ward (its standard_name: "
                             f"'{standard or 'none'}'); if it is {word}ward, name the pair with --currents-var U,V, "
                             "else turn it to east and north first")


def regularised(grid: Curvilinear, rows: slice, cols: slice, fields: list[np.ndarray], extent: Extent
                ) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """The window's fields on a regular latitude/longitude grid over the box at the product's spacing: (lat, lon,
    fields), longitudes continuous from the box's base."""
    step = grid.spacing
    mid = 0.5 * (extent.south + extent.north)
    lat_step, lon_step = step, step * lon_stretch(mid)
    lat = np.arange(extent.south - PAD * lat_step, extent.north + (PAD + 0.5) * lat_step, lat_step)
    lon = np.arange(extent.west - PAD * lon_step, extent.east + (PAD + 0.5) * lon_step, lon_step)
    if lat.size * lon.size > MAX_POINTS:
        raise OptionError(f"the box holds {lat.size} x {lon.size} of the curvilinear currents' points "
                          f"({step * 111.0:.2g} km apart), more than the {MAX_POINTS:,} they can be moved in at "
                          "once; plan a smaller --bbox")
    src_lat = np.ascontiguousarray(grid.lat[rows, cols])
    src_lon = np.ascontiguousarray(wrap_to(grid.lon[rows, cols], extent.lon_base))
    vertices, weights = _weights(_Key(src_lat, src_lon, lat, lon, mid))
    out = []
    for field in fields:
        values = np.asarray(field, dtype=float).ravel()[vertices]
        ok = np.isfinite(values)
        w = np.where(ok, weights, 0.0)
        total = w.sum(axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            value = np.where(total > 1e-12, (np.where(ok, values, 0.0) * w).sum(axis=1) / total, np.nan)
        out.append(value.reshape(lat.size, lon.size))
    return lat, lon, out


class _Key:
    """The points and the target grid, hashed by their bytes: every snapshot of a series shares one triangulation."""

    def __init__(self, src_lat, src_lon, lat, lon, mid):
        self.arrays = (src_lat, src_lon, lat, lon, np.array([mid]))
        digest = hashlib.blake2b(digest_size=16)
        for a in self.arrays:
            digest.update(np.ascontiguousarray(a).tobytes())
            digest.update(str(a.shape).encode())
        self.digest = digest.digest()

    def __hash__(self) -> int:
        return hash(self.digest)

    def __eq__(self, other) -> bool:
        return isinstance(other, _Key) and other.digest == self.digest


@lru_cache(maxsize=4)
def _weights(key: _Key) -> tuple[np.ndarray, np.ndarray]:
    """For each target point, the three product points of the triangle it lies in (flat indices; 0 with weight 0
    outside every triangle) and its barycentric weights."""
    src_lat, src_lon, lat, lon, mid = key.arrays
    scale = np.cos(np.radians(mid[0]))
    vertices = np.full((lat.size * lon.size, 3), -1, dtype=np.int64)
    weights = np.zeros((lat.size * lon.size, 3))
    _locate(src_lon * scale, src_lat, float(lon[0] * scale), float(lat[0]), float((lon[1] - lon[0]) * scale),
            float(lat[1] - lat[0]), lon.size, lat.size, vertices, weights)
    outside = vertices[:, 0] < 0
    vertices[outside] = 0
    return vertices, weights


@njit(cache=True)
def _locate(x: np.ndarray, y: np.ndarray, x0: float, y0: float, dx: float, dy: float, nx: int, ny: int,
            vertices: np.ndarray, weights: np.ndarray) -> None:
    """Each target point (x0 + i·dx, y0 + j·dy) inside a triangle of the product's cells (each cell (r, c)..(r + 1,
    c + 1) cut along its diagonal) gets that triangle's points and weights; the first triangle found keeps it."""
    rows, cols = x.shape
    for r in range(rows - 1):
        for c in range(cols - 1):
            for half in range(2):
                a = r * cols + c
                b = a + 1 if half == 0 else a + cols + 1
                d = a + cols + 1 if half == 0 else a + cols
                ax, ay = x.flat[a], y.flat[a]
                bx, by = x.flat[b], y.flat[b]
                cx, cy = x.flat[d], y.flat[d]
                det = (by - cy) * (ax - cx) + (cx - bx) * (ay - cy)
                if not (np.isfinite(det) and abs(det) > 0.0):
                    continue
                i0 = max(int(math.ceil((min(ax, bx, cx) - x0) / dx)), 0)
                i1 = min(int(math.floor((max(ax, bx, cx) - x0) / dx)), nx - 1)
                j0 = max(int(math.ceil((min(ay, by, cy) - y0) / dy)), 0)
                j1 = min(int(math.floor((max(ay, by, cy) - y0) / dy)), ny - 1)
                for j in range(j0, j1 + 1):
                    py = y0 + j * dy
                    for i in range(i0, i1 + 1):
                        k = j * nx + i
                        if vertices[k, 0] >= 0:
                            continue
                        px = x0 + i * dx
                        w1 = ((by - cy) * (px - cx) + (cx - bx) * (py - cy)) / det
                        w2 = ((cy - ay) * (px - cx) + (ax - cx) * (py - cy)) / det
                        w3 = 1.0 - w1 - w2
                        if w1 >= -1e-12 and w2 >= -1e-12 and w3 >= -1e-12:
                            vertices[k, 0], vertices[k, 1], vertices[k, 2] = a, b, d
                            weights[k, 0], weights[k, 1], weights[k, 2] = w1, w2, w3
