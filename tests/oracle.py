"""An independent implementation of the paper's edge model, solved with scipy's Dijkstra.

Written from the paper's equations (eqs. 5-12) with vectorised numpy; it shares no code with the
package, so planners checked against it are checked against the method, not against themselves.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra


def edges(u, v, depth, vg, cell, cost="time"):
    """(sources, targets, weights) of every travellable move, flat indices y*nx + x."""
    u, v = np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64)  # float32 currents, float64 arithmetic
    ny, nx = depth.shape
    water = (depth > 0) & np.isfinite(u) & np.isfinite(v)
    idx = np.arange(ny * nx).reshape(ny, nx)
    vc = np.hypot(np.nan_to_num(u), np.nan_to_num(v))
    theta_c = np.arctan2(np.nan_to_num(v), np.nan_to_num(u))
    src, dst, w = [], [], []
    for deg in range(0, 360, 45):
        theta = np.radians(deg)
        dx, dy = round(np.cos(theta)), round(np.sin(theta))
        ys, xs = np.mgrid[0:ny, 0:nx]
        tx, ty = xs + dx, ys + dy
        inside = (tx >= 0) & (tx < nx) & (ty >= 0) & (ty < ny)
        ok = inside & water
        ok[inside] &= water[ty[inside], tx[inside]]
        if dx and dy:
            cx = np.clip(tx, 0, nx - 1)
            cy = np.clip(ty, 0, ny - 1)
            ok &= water[ys, cx] & water[cy, xs]
        length = cell * np.hypot(dx, dy)
        if cost == "time":
            b = -2.0 * vc * np.cos(theta_c - theta)
            c = vc**2 - vg**2
            disc = b * b - 4.0 * c
            root = np.sqrt(np.where(disc >= 0, disc, 0.0))
            x1 = (-b + root) / 2.0
            x2 = (-b - root) / 2.0
            speed = np.maximum(np.where(x1 > 0, x1, 0.0), np.where(x2 > 0, x2, 0.0))  # the larger positive root
            ok &= (disc >= 0) & (speed > 0)
            weight = length / np.where(ok, speed, 1.0)
        else:
            weight = np.full(depth.shape, length)
        src.append(idx[ok])
        dst.append(idx[ty[ok], tx[ok]])
        w.append(weight[ok])
    return np.concatenate(src), np.concatenate(dst), np.concatenate(w)


def solve(u, v, depth, vg, cell, start, goal, cost="time", hop_penalty=0.0):
    """Optimal cost from start to goal cell ((x, y)); inf when unreachable."""
    ny, nx = depth.shape
    s, d, w = edges(u, v, depth, vg, cell, cost)
    graph = csr_matrix((w + hop_penalty, (s, d)), shape=(ny * nx, ny * nx))
    dist = dijkstra(graph, directed=True, indices=start[1] * nx + start[0])
    return float(dist[goal[1] * nx + goal[0]])


def path_cost(u, v, depth, vg, cell, cells, cost="time"):
    """Cost of a given cell path under the oracle's edges; inf if a step is not an edge."""
    nx = depth.shape[1]
    s, d, w = edges(u, v, depth, vg, cell, cost)
    table = dict(zip(zip(s.tolist(), d.tolist()), w.tolist(), strict=True))
    total = 0.0
    for (x0, y0), (x1, y1) in zip(cells[:-1], cells[1:], strict=True):
        key = (int(y0) * nx + int(x0), int(y1) * nx + int(x1))
        if key not in table:
            return float("inf")
        total += table[key]
    return total


# ---- the piecewise model of 16 and 32 moves, written from its definition (README, "Conventions") -------------

def move_set(n):
    """The paper's 8, plus (±1,±2), (±2,±1) for 16, plus (±1,±3), (±3,±1), (±2,±3), (±3,±2) for 32."""
    base = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]
    extra = {16: [(1, 2), (2, 1)], 32: [(1, 2), (2, 1), (1, 3), (3, 1), (2, 3), (3, 2)]}.get(n, [])
    return base + [(sx * a, sy * b) for a, b in extra for sx in (1, -1) for sy in (1, -1)]


def segment_pieces(dx, dy):
    """(cells with the length of segment inside each, in cells), and the cells beside corners passed exactly."""
    length = np.hypot(dx, dy)
    tx = [(k + 0.5) / dx for k in range(-4, 4) if dx and 0 < (k + 0.5) / dx < 1]
    ty = [(k + 0.5) / dy for k in range(-4, 4) if dy and 0 < (k + 0.5) / dy < 1]
    ts = np.unique(np.round(np.array([0.0, 1.0] + tx + ty), 12))
    pieces = []
    for a, b in zip(ts[:-1], ts[1:]):
        m = (a + b) / 2
        pieces.append((int(np.floor(m * dx + 0.5)), int(np.floor(m * dy + 0.5)), (b - a) * length))
    beside = []
    for t in tx:
        if any(abs(t - s) < 1e-12 for s in ty):  # x and y boundaries crossed together: a corner
            px, py = t * dx, t * dy
            around = {(int(np.floor(px + sx)), int(np.floor(py + sy))) for sx in (-0.5, 0.5) for sy in (-0.5, 0.5)}
            on = {(int(np.floor((t + e) * dx + 0.5)), int(np.floor((t + e) * dy + 0.5))) for e in (-1e-6, 1e-6)}
            beside += list(around - on)
    return pieces, beside


def _speed(u, v, ex, ey, vg):
    """The larger positive root of V² − 2(Vc·e)V + |Vc|² − Vg² = 0; NaN where there is none."""
    b = -2.0 * (u * ex + v * ey)
    c = u * u + v * v - vg * vg
    disc = b * b - 4.0 * c
    root = (-b + np.sqrt(np.where(disc >= 0, disc, 0.0))) / 2.0
    return np.where((disc >= 0) & (root > 0), root, np.nan)


def piecewise_edges(u, v, depth, vg, cell, neighbours, cost="time"):
    u, v = np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64)
    ny, nx = depth.shape
    water = (depth > 0) & np.isfinite(u) & np.isfinite(v)
    pad = 4
    wp = np.pad(water, pad, constant_values=False)
    up = np.pad(np.nan_to_num(u), pad)
    vp = np.pad(np.nan_to_num(v), pad)
    idx = np.arange(ny * nx).reshape(ny, nx)
    ys, xs = np.mgrid[0:ny, 0:nx]

    def shifted(a, ox, oy):
        return a[pad + oy:pad + oy + ny, pad + ox:pad + ox + nx]

    src, dst, w = [], [], []
    for dx, dy in move_set(neighbours):
        pieces, beside = segment_pieces(dx, dy)
        ok = water.copy()
        for ox, oy, _ in pieces:
            ok &= shifted(wp, ox, oy)
        for ox, oy in beside:
            ok &= shifted(wp, ox, oy)
        ex, ey = dx / np.hypot(dx, dy), dy / np.hypot(dx, dy)
        total = np.zeros((ny, nx))
        for ox, oy, piece in pieces:
            if cost == "time":
                total += piece * cell / _speed(shifted(up, ox, oy), shifted(vp, ox, oy), ex, ey, vg)
            else:
                total += piece * cell
        ok &= np.isfinite(total)
        src.append(idx[ok])
        dst.append(idx[ys[ok] + dy, xs[ok] + dx])
        w.append(total[ok])
    return np.concatenate(src), np.concatenate(dst), np.concatenate(w)


def solve_n(u, v, depth, vg, cell, start, goal, neighbours, cost="time"):
    """Optimal cost on 8 (the paper's model), 16 or 32 moves (the piecewise model); inf when unreachable."""
    if neighbours == 8:
        return solve(u, v, depth, vg, cell, start, goal, cost)
    ny, nx = depth.shape
    s, d, w = piecewise_edges(u, v, depth, vg, cell, neighbours, cost)
    graph = csr_matrix((w, (s, d)), shape=(ny * nx, ny * nx))
    return float(dijkstra(graph, directed=True, indices=start[1] * nx + start[0])[goal[1] * nx + goal[0]])


def path_cost_n(u, v, depth, vg, cell, cells, neighbours):
    """A path's time under the oracle's edges of that move set; inf if a step is not one of its edges."""
    if neighbours == 8:
        return path_cost(u, v, depth, vg, cell, cells)
    nx = depth.shape[1]
    s, d, w = piecewise_edges(u, v, depth, vg, cell, neighbours)
    table = dict(zip(zip(s.tolist(), d.tolist()), w.tolist(), strict=True))
    keys = [(int(y0) * nx + int(x0), int(y1) * nx + int(x1)) for (x0, y0), (x1, y1) in zip(cells[:-1], cells[1:])]
    return sum(table.get(k, float("inf")) for k in keys)
