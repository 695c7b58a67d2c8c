"""The glider as a particle: one glide cycle integrated with RK4 at a fixed step (compiled).

Horizontal velocity is Vg along the commanded heading plus the current at the vehicle's position,
depth and time (bilinear in space, linear in depth and time). Its depth is z(s) = h − |2γ·s − h| after
s horizontal metres, so a cycle of dive depth h ends after f = h/γ metres, at the surface. A yo between
surfacings turns at a top depth instead of the surface: from top a down to h and up to top b, the excursion
e = h − (a + b)/2 sets f = e/γ, and z(s) = e − |2γ·s − e| + a + (b − a)·s/f. At a fixed
pitch (the water frame, what a glider does) s is the distance through the water, s = Vg·t, and the cycle
lasts h/(γ·Vg) wherever the currents carry it; in the paper's ground frame s is the distance made good
from where the cycle began (the vehicle adjusts its pitch so that h = γ × the distance between surfacings).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..ahead_of_time import ahead_of_time
from ..ocean.flow import FlowField
from ..ocean.sample import current_at

SURFACED = 0
GROUNDED = 1
LEFT_GRID = 2
BEACHED = 3
TIMED_OUT = 4
OUTCOMES = ("surfaced", "grounded", "left_grid", "beached", "timed_out")



@njit(cache=True)
def _rate(u, v, times, depths, x0, y0, cell, x, y, s, t, hx, hy, vg, h, slope, scale, water, a, da):
    z = h - abs(slope * s - h) + a + da * s
    cu, cv = current_at(u, v, times, depths, x0, y0, cell, x, y, max(z, 0.0), t, scale)
    gx = vg * hx + cu
    gy = vg * hy + cv
    return gx, gy, (vg if water else math.hypot(gx, gy))


@njit(cache=True)
def _rk4(u, v, times, depths, x0, y0, cell, x, y, s, t, dt, hx, hy, vg, h, slope, scale, water, a, da):
    k1x, k1y, k1s = _rate(u, v, times, depths, x0, y0, cell, x, y, s, t, hx, hy, vg, h, slope, scale, water, a, da)
    k2x, k2y, k2s = _rate(u, v, times, depths, x0, y0, cell, x + 0.5 * dt * k1x, y + 0.5 * dt * k1y,
                          s + 0.5 * dt * k1s, t + 0.5 * dt, hx, hy, vg, h, slope, scale, water, a, da)
    k3x, k3y, k3s = _rate(u, v, times, depths, x0, y0, cell, x + 0.5 * dt * k2x, y + 0.5 * dt * k2y,
                          s + 0.5 * dt * k2s, t + 0.5 * dt, hx, hy, vg, h, slope, scale, water, a, da)
    k4x, k4y, k4s = _rate(u, v, times, depths, x0, y0, cell, x + dt * k3x, y + dt * k3y, s + dt * k3s, t + dt,
                          hx, hy, vg, h, slope, scale, water, a, da)
    return (x + dt / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x), y + dt / 6.0 * (k1y + 2 * k2y + 2 * k3y + k4y),
            s + dt / 6.0 * (k1s + 2 * k2s + 2 * k3s + k4s))


@njit(cache=True)
def _seabed(depth: np.ndarray, x0: float, y0: float, cell: float, x: float, y: float) -> float:
    """Water depth of the cell under (x, y); NaN outside the grid."""
    ny, nx = depth.shape
    i = int(math.floor((x - x0) / cell + 0.5))
    j = int(math.floor((y - y0) / cell + 0.5))
    if i < 0 or j < 0 or i >= nx or j >= ny:
        return np.nan
    return depth[j, i]


@ahead_of_time("Tuple((f8[:,::1], i8))(f4[:,:,:,::1], f4[:,:,:,::1], f8[::1], f8[::1], f8, f8, f8, f8[:,::1], "
               + "f8, " * 10 + "b1, f8, f8, f8)")
@njit(cache=True)
def fly_cycle(u, v, times, depths, x0, y0, cell, seabed, x, y, t, heading_rad, dive_m, glide_ratio, vg, dt,
              max_time, scale, water, altitude, top0, top1):
    """Fly one cycle down to `dive_m` from depth `top0` at (x, y, t) up to depth `top1` (0: the surface); return
    samples (t, x, y, z) and the outcome code.

    With `altitude` > 0 the vehicle has an altimeter: on the way down it inflects early where the seabed comes
    within `altitude` below it (a shallower V, as a glider's d_target_altitude does); on the way up a seabed
    rising faster than it climbs still grounds it.
    """
    hx = math.sin(heading_rad)
    hy = math.cos(heading_rad)
    slope = 2.0 * glide_ratio
    a = top0
    dive_m = max(dive_m - 0.5 * (top0 + top1), 0.0)  # the excursion: the V below the line joining its tops
    f = dive_m / glide_ratio if dive_m > 0 else 0.0
    da = (top1 - top0) / f if f > 0 else 0.0
    cap = int(max_time / dt) + 3
    out = np.empty((cap, 4))
    out[0, 0] = t
    out[0, 1] = x
    out[0, 2] = y
    out[0, 3] = top0
    n = 1
    s = 0.0
    xs = x
    ys = y
    t_end = t + max_time
    code = TIMED_OUT
    while n < cap:
        nx_, ny_, ns = _rk4(u, v, times, depths, x0, y0, cell, x, y, s, t, dt, hx, hy, vg, dive_m, slope, scale, water,
                            a, da)
        if not water:
            ns = math.hypot(nx_ - xs, ny_ - ys)  # the distance made good
        step = dt
        mark = 0.5 * f if s < 0.5 * f else f  # end the step exactly at the deepest point and at the surface
        if ns >= mark:
            for _ in range(4):  # secant steps onto the mark: ground speed changes with depth along the step
                step = step * (mark - s) / (ns - s) if ns > s else step
                nx_, ny_, ns = _rk4(u, v, times, depths, x0, y0, cell, x, y, s, t, step, hx, hy, vg, dive_m, slope,
                                    scale, water, a, da)
                if not water:
                    ns = math.hypot(nx_ - xs, ny_ - ys)
                if abs(ns - mark) <= 1e-9 * max(mark, 1.0):
                    break
            ns = mark
        z = dive_m - abs(slope * ns - dive_m) + a + da * ns
        floor = _seabed(seabed, x0, y0, cell, nx_, ny_)
        if math.isnan(floor):
            code = LEFT_GRID
        elif floor <= 0.0:
            code = BEACHED
        elif z >= floor:
            code = GROUNDED
        else:
            x, y, s, t = nx_, ny_, ns, t + step
            out[n, 0] = t
            out[n, 1] = x
            out[n, 2] = y
            out[n, 3] = max(z, 0.0)
            n += 1
            if s >= f:
                code = SURFACED
                break
            if altitude > 0.0 and s < 0.5 * f and floor - z <= altitude:
                dive_m = slope * s  # inflect here: the apex of a shallower V, which now ends at twice this distance
                f = dive_m / glide_ratio
                a = z - dive_m - (top1 - z + dive_m) * s / max(f - s, 1e-9)  # the line to top1 through here
                da = (top1 - a) / f
            if t >= t_end:
                code = TIMED_OUT
                break
            continue
        # stop at the point of contact: bisect the step for the first fraction that meets the obstacle
        lo = 0.0
        hi = 1.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            mx, my, ms = _rk4(u, v, times, depths, x0, y0, cell, x, y, s, t, step * mid, hx, hy, vg, dive_m, slope,
                              scale, water, a, da)
            if not water:
                ms = math.hypot(mx - xs, my - ys)
            mz = dive_m - abs(slope * ms - dive_m) + a + da * ms
            mf = _seabed(seabed, x0, y0, cell, mx, my)
            blocked = math.isnan(mf) or mf <= 0.0 or (code == GROUNDED and mz >= mf)
            if blocked:
                hi = mid
            else:
                lo = mid
        x, y, s = _rk4(u, v, times, depths, x0, y0, cell, x, y, s, t, step * lo, hx, hy, vg, dive_m, slope, scale,
                       water, a, da)
        if not water:
            s = math.hypot(x - xs, y - ys)
        t = t + step * lo
        out[n, 0] = t
        out[n, 1] = x
        out[n, 2] = y
        out[n, 3] = max(dive_m - abs(slope * s - dive_m) + a + da * s, 0.0)
        n += 1
        break
    return out[:n].copy(), code


def glide_through(flow: FlowField, seabed: np.ndarray, x: float, y: float, t: float, heading_rad: float,
                  dive_m: float, *, ratio: float, vg: float, water: bool, dt: float, max_time: float,
                  altitude: float = 0.0, tops: tuple[float, float] = (0.0, 0.0)) -> tuple[np.ndarray, int]:
    """One glide cycle through `flow` over `seabed`: the one place a flow is taken apart for the compiled kernel
    (`fly_cycle`), so every caller passes the flow as one value."""
    return fly_cycle(flow.u, flow.v, flow.times_s, flow.depths_m, flow.x0, flow.y0, flow.cell, seabed, x, y, t,
                     heading_rad, dive_m, ratio, vg, dt, max_time, flow.scale, water, altitude, tops[0], tops[1])


@njit(cache=True)
def _drift(u, v, times, depths, x0, y0, cell, x, y, t, duration, dt, scale):
    n = max(int(math.ceil(duration / dt)), 1)
    step = duration / n
    out = np.empty((n + 1, 4))
    out[0, 0], out[0, 1], out[0, 2], out[0, 3] = t, x, y, 0.0
    t0 = t
    for i in range(n):
        k1x, k1y = current_at(u, v, times, depths, x0, y0, cell, x, y, 0.0, t, scale)
        k2x, k2y = current_at(u, v, times, depths, x0, y0, cell, x + 0.5 * step * k1x, y + 0.5 * step * k1y, 0.0,
                              t + 0.5 * step, scale)
        k3x, k3y = current_at(u, v, times, depths, x0, y0, cell, x + 0.5 * step * k2x, y + 0.5 * step * k2y, 0.0,
                              t + 0.5 * step, scale)
        k4x, k4y = current_at(u, v, times, depths, x0, y0, cell, x + step * k3x, y + step * k3y, 0.0, t + step, scale)
        x += step / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x)
        y += step / 6.0 * (k1y + 2 * k2y + 2 * k3y + k4y)
        t = t0 + duration * (i + 1) / n  # ends exactly after the duration
        out[i + 1, 0], out[i + 1, 1], out[i + 1, 2], out[i + 1, 3] = t, x, y, 0.0
    return out


def drift_at_surface(flow: FlowField, x: float, y: float, t: float, duration_s: float,
                     dt: float = 60.0) -> np.ndarray:
    """The vehicle at the surface for `duration_s` (the fix and the call home), carried by the surface current:
    samples (t, x, y, 0)."""
    if duration_s <= 0:
        return np.array([[t, x, y, 0.0]])
    return _drift(flow.u, flow.v, flow.times_s, flow.depths_m, flow.x0, flow.y0, flow.cell, x, y, t, duration_s,
                  dt, flow.scale)
