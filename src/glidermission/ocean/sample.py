"""The current at a point: bilinear between cell centres, linear in depth and time (compiled); what a glide feels
and what the continuous planning model flies through."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..ahead_of_time import ahead_of_time


@njit(cache=True)
def _bracket(axis: np.ndarray, value: float) -> tuple[int, float]:
    n = axis.size
    if n == 1 or value <= axis[0]:
        return 0, 0.0
    if value >= axis[n - 1]:
        return n - 2, 1.0
    i = np.searchsorted(axis, value) - 1
    return i, (value - axis[i]) / (axis[i + 1] - axis[i])


LAND = -32768  # no current in a packed forecast series (ocean/series.py)


@njit(cache=True)
def _plane(f: np.ndarray, it: int, iz: int, fx: float, fy: float, scale: float) -> float:
    """Bilinear value (× scale: m/s) at fractional cell coordinates; land corners (NaN, or LAND when packed) drop
    out."""
    ny, nx = f.shape[2], f.shape[3]
    i = min(max(int(math.floor(fx)), 0), max(nx - 2, 0))
    j = min(max(int(math.floor(fy)), 0), max(ny - 2, 0))
    tx = min(max(fx - i, 0.0), 1.0) if nx > 1 else 0.0
    ty = min(max(fy - j, 0.0), 1.0) if ny > 1 else 0.0
    total = 0.0
    weight = 0.0
    for dj in range(2):
        for di in range(2):
            w = (tx if di else 1.0 - tx) * (ty if dj else 1.0 - ty)
            if w == 0.0:
                continue
            val = f[it, iz, min(j + dj, ny - 1), min(i + di, nx - 1)]
            if val != LAND and not math.isnan(val):
                total += w * val
                weight += w
    return total / weight * scale if weight > 0.0 else 0.0


@ahead_of_time("UniTuple(f8, 2)(f4[:,:,:,::1], f4[:,:,:,::1], f8[::1], f8[::1], f8, f8, f8, f8, f8, f8, f8, f8)")
@njit(cache=True)
def current_at(u: np.ndarray, v: np.ndarray, times: np.ndarray, depths: np.ndarray, x0: float, y0: float,
               cell: float, x: float, y: float, z: float, t: float, scale: float = 1.0) -> tuple[float, float]:
    """The current at a point, depth and time, bilinear between cell centres: what the glide feels."""
    fx = (x - x0) / cell
    fy = (y - y0) / cell
    it, wt = _bracket(times, t)
    iz, wz = _bracket(depths, z)
    cu = 0.0
    cv = 0.0
    for a in range(2 if times.size > 1 else 1):
        for b in range(2 if depths.size > 1 else 1):
            w = (wt if a else 1.0 - wt) if times.size > 1 else 1.0
            w *= (wz if b else 1.0 - wz) if depths.size > 1 else 1.0
            if w == 0.0:
                continue
            cu += w * _plane(u, it + a, iz + b, fx, fy, scale)
            cv += w * _plane(v, it + a, iz + b, fx, fy, scale)
    return cu, cv


@njit(cache=True)
def currents_along(u: np.ndarray, v: np.ndarray, times: np.ndarray, depths: np.ndarray, x0: float, y0: float,
                   cell: float, xs: np.ndarray, ys: np.ndarray, zs: np.ndarray, ts: np.ndarray,
                   scale: float = 1.0) -> np.ndarray:
    """current_at at every sample of a track: (n, 2) east and north, m/s."""
    out = np.empty((xs.size, 2))
    for i in range(xs.size):
        out[i, 0], out[i, 1] = current_at(u, v, times, depths, x0, y0, cell, xs[i], ys[i], zs[i], ts[i], scale)
    return out
