"""The glide written again from the model, for tests to check the simulator and the planners against: the
current bilinear between cell centres (land corners left out, the others re-weighted; README), one cycle flown
at Vg along the heading plus the current by plain RK4."""

from __future__ import annotations

import math

import numpy as np

from glidermission.travel import GlideSettings


def current(grid, x, y):
    """Bilinear between cell centres, land corners left out and the others re-weighted (README, the simulator)."""
    fx = min(max((x - grid.x[0]) / grid.cell_size_m, 0.0), grid.cols - 1.0)
    fy = min(max((y - grid.y[0]) / grid.cell_size_m, 0.0), grid.rows - 1.0)
    i, j = min(int(fx), grid.cols - 2), min(int(fy), grid.rows - 2)
    tx, ty = fx - i, fy - j
    total_u = total_v = weight = 0.0
    for di, dj, w in ((0, 0, (1 - tx) * (1 - ty)), (1, 0, tx * (1 - ty)), (0, 1, (1 - tx) * ty), (1, 1, tx * ty)):
        cu, cv = grid.u[j + dj, i + di], grid.v[j + dj, i + di]
        if w > 0 and np.isfinite(cu) and np.isfinite(cv):
            total_u += w * cu
            total_v += w * cv
            weight += w
    return (total_u / weight, total_v / weight) if weight > 0 else (0.0, 0.0)


def fly(grid, x, y, heading_deg, dive, glide: GlideSettings, dt=5.0):
    """One cycle at Vg along the heading plus the current: through the water for h/(γ·Vg) seconds, or on the
    ground until the distance made good is h/γ. Plain RK4."""
    hx, hy = math.sin(math.radians(heading_deg)), math.cos(math.radians(heading_deg))
    vg = glide.speed_mps

    def rate(px, py):
        cu, cv = current(grid, px, py)
        return vg * hx + cu, vg * hy + cv

    def step(px, py, h):
        k1 = rate(px, py)
        k2 = rate(px + h / 2 * k1[0], py + h / 2 * k1[1])
        k3 = rate(px + h / 2 * k2[0], py + h / 2 * k2[1])
        k4 = rate(px + h * k3[0], py + h * k3[1])
        return (px + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
                py + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]))

    if glide.glide_frame == "water":
        remaining = dive / (glide.glide_ratio * vg)
        while remaining > 1e-9:
            h = min(dt, remaining)
            x, y = step(x, y, h)
            remaining -= h
        return x, y
    goal, x0, y0 = dive / glide.glide_ratio, x, y
    while True:
        nx, ny = step(x, y, dt)
        if math.hypot(nx - x0, ny - y0) >= goal:
            lo, hi = 0.0, dt
            for _ in range(60):
                mid = (lo + hi) / 2
                px, py = step(x, y, mid)
                lo, hi = (mid, hi) if math.hypot(px - x0, py - y0) < goal else (lo, mid)
            return step(x, y, lo)
        x, y = nx, ny
