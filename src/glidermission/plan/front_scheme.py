"""The level-set front's numerics (compiled): second-order ENO differences, the upwinded rate of φ_t + Vg·|∇φ| +
c·∇φ = 0, and the reinitialisation that keeps φ the distance from the front, so that the band stays narrow."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

SWEEP = 3  # pseudo-time iterations of each reinitialisation (half a cell each)
OPEN = 2  # in the kernels' water mask: glidable, with no wall or edge within two cells along the axes


@njit(cache=True)
def _side(phi, glidable, x, y, dx, dy):
    """φ one and two cells along (dx, dy); beyond a wall the last value on this side of it (no gradient across)."""
    ny, nx = phi.shape
    a = phi[y, x]
    x1, y1 = x + dx, y + dy
    if not (0 <= x1 < nx and 0 <= y1 < ny and glidable[y1, x1]):
        return a, a
    b = phi[y1, x1]
    x2, y2 = x1 + dx, y1 + dy
    if not (0 <= x2 < nx and 0 <= y2 < ny and glidable[y2, x2]):
        return b, b
    return b, phi[y2, x2]


@njit(cache=True, inline="always")
def _minmod(a, b):
    if a * b <= 0.0:
        return 0.0
    return a if abs(a) < abs(b) else b


@njit(cache=True, inline="always")
def _differences(a, m1, m2, p1, p2, per):
    """Second-order ENO one-sided differences (backward, forward) from φ at -2, -1, 0 (a), +1, +2 cells; `per` is
    1 / the cell size (a product, not a division, in the innermost loop)."""
    here = p1 - 2.0 * a + m1
    back = (a - m1 + 0.5 * _minmod(a - 2.0 * m1 + m2, here)) * per
    fwd = (p1 - a - 0.5 * _minmod(p2 - 2.0 * p1 + a, here)) * per
    return back, fwd


@njit(cache=True, inline="always")
def _gradients(phi, glidable, x, y, per):
    """Second-order ENO one-sided differences along x and along y (backward, forward each), with one test of the
    mask for both (one per axis measured slower)."""
    a = phi[y, x]
    if glidable[y, x] == OPEN:  # no wall or edge within two cells: the common case, read directly
        dmx, dpx = _differences(a, phi[y, x - 1], phi[y, x - 2], phi[y, x + 1], phi[y, x + 2], per)
        dmy, dpy = _differences(a, phi[y - 1, x], phi[y - 2, x], phi[y + 1, x], phi[y + 2, x], per)
        return dmx, dpx, dmy, dpy
    m1, m2 = _side(phi, glidable, x, y, -1, 0)
    p1, p2 = _side(phi, glidable, x, y, 1, 0)
    dmx, dpx = _differences(a, m1, m2, p1, p2, per)
    m1, m2 = _side(phi, glidable, x, y, 0, -1)
    p1, p2 = _side(phi, glidable, x, y, 0, 1)
    dmy, dpy = _differences(a, m1, m2, p1, p2, per)
    return dmx, dpx, dmy, dpy


@njit(cache=True, inline="always")
def rate(phi, glidable, us, vs, scale, i, j, w, x, y, vg, per):
    """Vg·|∇φ| + c·∇φ at a cell, upwinded (`per`: 1 / the cell size)."""
    dmx, dpx, dmy, dpy = _gradients(phi, glidable, x, y, per)
    bx, fx, by, fy = max(dmx, 0.0), min(dpx, 0.0), max(dmy, 0.0), min(dpy, 0.0)
    grad = math.sqrt(bx * bx + fx * fx + by * by + fy * fy)
    if w == 0.0:  # currents that do not change in time, or the ends of a series
        cu, cv = us[i, y, x] * scale, vs[i, y, x] * scale
    else:
        cu = ((1.0 - w) * us[i, y, x] + w * us[j, y, x]) * scale
        cv = ((1.0 - w) * vs[i, y, x] + w * vs[j, y, x]) * scale
    return vg * grad + cu * (dmx if cu > 0.0 else dpx) + cv * (dmy if cv > 0.0 else dpy)


@njit(cache=True, inline="always")
def _distance(phi0, glidable, x, y, cell):
    """A cell beside the front: its distance to it from the values before reinitialising (Russo & Smereka 2000), or
    nan when no neighbour is across the front."""
    ny, nx = phi0.shape
    a = phi0[y, x]
    near = a == 0.0
    spread = 0.0
    east = west = north = south = a
    if x + 1 < nx and glidable[y, x + 1]:
        east = phi0[y, x + 1]
    if x > 0 and glidable[y, x - 1]:
        west = phi0[y, x - 1]
    if y + 1 < ny and glidable[y + 1, x]:
        north = phi0[y + 1, x]
    if y > 0 and glidable[y - 1, x]:
        south = phi0[y - 1, x]
    for b in (east, west, north, south):
        near = near or a * b < 0.0
        spread = max(spread, abs(b - a))
    if not near:
        return math.nan
    spread = max(spread, 0.5 * math.hypot(east - west, north - south), 1e-12)
    return cell * a / spread


@njit(cache=True)
def reinit(phi, phi0, glidable, wx, wy, count, new, cell, band):
    """φ back to the signed distance from its zero level, which the scheme flattens away from it and so widens the
    band: φ_τ + sign(φ0)(|∇φ| − 1) = 0 with Godunov differences, the cells beside the front held to their subcell
    distance so that the front does not move."""
    per = 1.0 / cell
    for _ in range(SWEEP):
        for k in range(count):
            y, x = wy[k], wx[k]
            a = phi[y, x]
            s0 = phi0[y, x]
            d = _distance(phi0, glidable, x, y, cell)
            if math.isfinite(d):
                new[k] = a - 0.5 * ((1.0 if s0 > 0.0 else -1.0) * abs(a) - d)
                continue
            dmx, dpx, dmy, dpy = _gradients(phi, glidable, x, y, per)
            if s0 > 0.0:
                g = math.sqrt(max(max(dmx, 0.0) ** 2, min(dpx, 0.0) ** 2) + max(max(dmy, 0.0) ** 2, min(dpy, 0.0) ** 2))
                new[k] = min(a - 0.5 * cell * (g - 1.0), band)
            else:
                g = math.sqrt(max(min(dmx, 0.0) ** 2, max(dpx, 0.0) ** 2) + max(min(dmy, 0.0) ** 2, max(dpy, 0.0) ** 2))
                new[k] = max(a + 0.5 * cell * (g - 1.0), -band)
        for k in range(count):
            phi[wy[k], wx[k]] = new[k]


def water_mask(glidable: np.ndarray) -> np.ndarray:
    """The kernels' mask: 0 wall, 1 water, OPEN water whose stencil needs no checks."""
    padded = np.pad(glidable, 2, constant_values=False)
    free = glidable.copy()
    for k in (-2, -1, 1, 2):
        free &= np.roll(padded, k, axis=0)[2:-2, 2:-2] & np.roll(padded, k, axis=1)[2:-2, 2:-2]
    return np.where(free, OPEN, glidable.astype(np.uint8)).astype(np.uint8)
