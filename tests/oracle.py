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
