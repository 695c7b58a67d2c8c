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
def _bilinear(field_lat: np.ndarray, field_lon: np.ndarray, data: np.ndarray, lat: np.ndarray, lon: np.ndarray,
              out: np.ndarray) -> None:
    last_i, last_j = field_lat.size - 2, field_lon.size - 2
    for p in range(lat.size):
        i = min(max(np.searchsorted(field_lat, lat[p]) - 1, 0), last_i)
        j = min(max(np.searchsorted(field_lon, lon[p]) - 1, 0), last_j)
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


def bilinear(field_lat: np.ndarray, field_lon: np.ndarray, data: np.ndarray, lat: np.ndarray,
             lon: np.ndarray) -> np.ndarray:
    """Bilinear values at (lat, lon) points; NaN corners drop out and the others are re-weighted.

    Points outside the window are NaN. Weights are renormalised over valid corners so that the
    coarse land mask of a current product does not eat a coastal strip (bathymetry draws the coast).
    Compiled, one point at a time: a basin's 23 M cells need no array of weights, no temporaries.
    """
    if field_lat.size < 2 or field_lon.size < 2:
        return np.full(lat.shape, np.nan)
    out = np.empty(lat.shape)
    _bilinear(np.ascontiguousarray(field_lat, dtype=np.float64), np.ascontiguousarray(field_lon, dtype=np.float64),
              np.ascontiguousarray(data, dtype=np.float64), np.ascontiguousarray(lat, dtype=np.float64).ravel(),
              np.ascontiguousarray(lon, dtype=np.float64).ravel(), out.ravel())
    return out


@njit(cache=True)
def _corner_min(field_lat: np.ndarray, field_lon: np.ndarray, data: np.ndarray, lat: np.ndarray, lon: np.ndarray,
                out: np.ndarray) -> None:
    last_i, last_j = field_lat.size - 2, field_lon.size - 2
    for p in range(lat.size):
        if lat[p] < field_lat[0] or lat[p] > field_lat[-1] or lon[p] < field_lon[0] or lon[p] > field_lon[-1]:
            out[p] = np.nan
            continue
        i = min(max(np.searchsorted(field_lat, lat[p]) - 1, 0), last_i)
        j = min(max(np.searchsorted(field_lon, lon[p]) - 1, 0), last_j)
        best = np.inf
        for di in range(2):
            for dj in range(2):
                value = data[i + di, j + dj]
                best = min(best, value if np.isfinite(value) else -np.inf)
        out[p] = best


def corner_min(field_lat: np.ndarray, field_lon: np.ndarray, data: np.ndarray, lat: np.ndarray,
               lon: np.ndarray) -> np.ndarray:
    """Shallowest of the four samples around each point (NaN counts as land: −inf). Compiled, one point at a
    time: on a grid finer than its bathymetry most of a basin's cells come here."""
    if field_lat.size < 2 or field_lon.size < 2:
        return np.full(lat.shape, np.nan)
    out = np.empty(lat.shape)
    _corner_min(np.ascontiguousarray(field_lat, dtype=np.float64), np.ascontiguousarray(field_lon, dtype=np.float64),
                np.ascontiguousarray(data, dtype=np.float64), np.ascontiguousarray(lat, dtype=np.float64).ravel(),
                np.ascontiguousarray(lon, dtype=np.float64).ravel(), out.ravel())
    return out
