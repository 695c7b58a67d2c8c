"""GeoField: values on a regular lat/lon window, as read from a product before regridding."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass(frozen=True)
class GeoField:
    """Arrays ``[lat, lon]`` on ascending latitude and continuous ascending longitude (degrees)."""

    lat: np.ndarray
    lon: np.ndarray
    values: tuple[np.ndarray, ...]
    time: str | None = None


@njit(cache=True)
def _below(axis: np.ndarray, value: float) -> int:
    """The index of the sample at or below `value` on an ascending axis, clamped to the last interval."""
    return min(max(np.searchsorted(axis, value) - 1, 0), axis.size - 2)


@njit(cache=True)
def _bilinear(field_lat: np.ndarray, field_lon: np.ndarray, data: np.ndarray, lat: np.ndarray, lon: np.ndarray,
              out: np.ndarray) -> None:
    for p in range(lat.size):
        i, j = _below(field_lat, lat[p]), _below(field_lon, lon[p])
        ty = (lat[p] - field_lat[i]) / (field_lat[i + 1] - field_lat[i])
        tx = (lon[p] - field_lon[j]) / (field_lon[j + 1] - field_lon[j])
        if ty < -1e-9 or ty > 1 + 1e-9 or tx < -1e-9 or tx > 1 + 1e-9:
            out[p] = np.nan
            continue
        total = 0.0
        weight = 0.0
        for di, dj, w in ((0, 0, (1 - ty) * (1 - tx)), (0, 1, (1 - ty) * tx), (1, 0, ty * (1 - tx)),
                          (1, 1, ty * tx)):
            corner = data[i + di, j + dj]
            if np.isfinite(corner):
                total += corner * w
                weight += w
        out[p] = total / weight if weight > 1e-12 else np.nan


@njit(cache=True)
def _corner_min(field_lat: np.ndarray, field_lon: np.ndarray, data: np.ndarray, lat: np.ndarray, lon: np.ndarray,
                out: np.ndarray) -> None:
    for p in range(lat.size):
        if lat[p] < field_lat[0] or lat[p] > field_lat[-1] or lon[p] < field_lon[0] or lon[p] > field_lon[-1]:
            out[p] = np.nan
            continue
        i, j = _below(field_lat, lat[p]), _below(field_lon, lon[p])
        best = np.inf
        for di in range(2):
            for dj in range(2):
                value = data[i + di, j + dj]
                best = min(best, value if np.isfinite(value) else -np.inf)
        out[p] = best


def _at_points(kernel, field_lat: np.ndarray, field_lon: np.ndarray, data: np.ndarray, lat: np.ndarray,
               lon: np.ndarray) -> np.ndarray:
    """A compiled pass over the points (lat, lon) of any shape, one value each (NaN when the window has no cell)."""
    if field_lat.size < 2 or field_lon.size < 2:
        return np.full(np.shape(lat), np.nan)
    out = np.empty(np.shape(lat))
    kernel(*(np.ascontiguousarray(a, dtype=np.float64) for a in (field_lat, field_lon, data)),
           np.ascontiguousarray(lat, dtype=np.float64).ravel(), np.ascontiguousarray(lon, dtype=np.float64).ravel(),
           out.ravel())
    return out


def bilinear(field_lat: np.ndarray, field_lon: np.ndarray, data: np.ndarray, lat: np.ndarray,
             lon: np.ndarray) -> np.ndarray:
    """Bilinear values at (lat, lon) points; NaN corners drop out and the others are re-weighted.

    Points outside the window are NaN. Weights are renormalised over valid corners so that the
    coarse land mask of a current product does not eat a coastal strip (bathymetry draws the coast).
    Compiled, one point at a time: a basin's 23 M cells need no array of weights, no temporaries.
    """
    return _at_points(_bilinear, field_lat, field_lon, data, lat, lon)


def corner_min(field_lat: np.ndarray, field_lon: np.ndarray, data: np.ndarray, lat: np.ndarray,
               lon: np.ndarray) -> np.ndarray:
    """Shallowest of the four samples around each point (NaN counts as land: −inf). Compiled, one point at a
    time: on a grid finer than its bathymetry most of a basin's cells come here."""
    return _at_points(_corner_min, field_lat, field_lon, data, lat, lon)
