"""GeoField: values on a regular lat/lon window, as read from a product before regridding."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GeoField:
    """Arrays ``[lat, lon]`` on ascending latitude and continuous ascending longitude (degrees)."""

    lat: np.ndarray
    lon: np.ndarray
    values: tuple[np.ndarray, ...]
    time: str | None = None


@dataclass(frozen=True)
class BilinearPlan:
    """Where points fall among a window's samples: the same for every snapshot of a product, so made once."""

    i: np.ndarray
    j: np.ndarray
    tx: np.ndarray
    ty: np.ndarray
    outside: np.ndarray


def bilinear_plan(field_lat: np.ndarray, field_lon: np.ndarray, lat: np.ndarray, lon: np.ndarray) -> BilinearPlan:
    """Where each point falls among a window's samples, made once for every snapshot."""
    i = np.clip(np.searchsorted(field_lat, lat) - 1, 0, field_lat.size - 2)
    j = np.clip(np.searchsorted(field_lon, lon) - 1, 0, field_lon.size - 2)
    ty = (lat - field_lat[i]) / (field_lat[i + 1] - field_lat[i])
    tx = (lon - field_lon[j]) / (field_lon[j + 1] - field_lon[j])
    outside = (ty < -1e-9) | (ty > 1 + 1e-9) | (tx < -1e-9) | (tx > 1 + 1e-9)
    return BilinearPlan(i=i, j=j, tx=tx, ty=ty, outside=outside)


def bilinear(field_lat: np.ndarray, field_lon: np.ndarray, data: np.ndarray, lat: np.ndarray,
             lon: np.ndarray, plan: BilinearPlan | None = None) -> np.ndarray:
    """Bilinear values at (lat, lon) points; NaN corners drop out and the others are re-weighted.

    Points outside the window are NaN. Weights are renormalised over valid corners so that the
    coarse land mask of a current product does not eat a coastal strip (bathymetry draws the coast).
    """
    if field_lat.size < 2 or field_lon.size < 2:
        return np.full(lat.shape, np.nan)
    p = plan or bilinear_plan(field_lat, field_lon, lat, lon)
    i, j, tx, ty, outside = p.i, p.j, p.tx, p.ty, p.outside
    total = np.zeros(lat.shape)
    weight = np.zeros(lat.shape)
    for di, dj, w in ((0, 0, (1 - ty) * (1 - tx)), (0, 1, (1 - ty) * tx), (1, 0, ty * (1 - tx)), (1, 1, ty * tx)):
        corner = data[i + di, j + dj]
        ok = np.isfinite(corner)
        total += np.where(ok, corner * w, 0.0)
        weight += np.where(ok, w, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = total / weight
    out[(weight <= 1e-12) | outside] = np.nan
    return out


def corner_min(field_lat: np.ndarray, field_lon: np.ndarray, data: np.ndarray, lat: np.ndarray,
               lon: np.ndarray) -> np.ndarray:
    """Shallowest of the four samples around each point (NaN counts as land: −inf)."""
    if field_lat.size < 2 or field_lon.size < 2:
        return np.full(lat.shape, np.nan)
    i = np.clip(np.searchsorted(field_lat, lat) - 1, 0, field_lat.size - 2)
    j = np.clip(np.searchsorted(field_lon, lon) - 1, 0, field_lon.size - 2)
    safe = np.where(np.isfinite(data), data, -np.inf)
    out = np.minimum(np.minimum(safe[i, j], safe[i, j + 1]), np.minimum(safe[i + 1, j], safe[i + 1, j + 1]))
    outside = (lat < field_lat[0]) | (lat > field_lat[-1]) | (lon < field_lon[0]) | (lon > field_lon[-1])
    out[outside] = np.nan
    return out
