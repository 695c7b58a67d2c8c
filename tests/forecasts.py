"""Test-side currents that change in time: series grids and files, and the earliest arrival over them by a
label-setting search written from the model (every move flown with the currents of its departure)."""

from __future__ import annotations

import heapq
import math

import netCDF4
import numpy as np
import oracle
from conftest import make_grid, random_field

from glidermission.ocean.gridmap import GridMap
from glidermission.ocean.series import CurrentSeries
from glidermission.ocean.synthetic import georeference

START = "2020-01-01T00:00:00Z"  # the forecasts' first snapshot
SPEED = 0.4
STEP = 2e-4  # m/s per count: a forecast series is kept packed in int16 (README, "Currents that change in time")


def packed(values):
    """The currents as a series holds them: rounded to whole counts of 0.2 mm/s."""
    return np.round(np.asarray(values, dtype=float) / STEP) * STEP


def series_grid(u_snaps, v_snaps, depth, times, cell=1000.0):
    """A GridMap whose currents change in time."""
    from dataclasses import replace

    u = np.round(np.asarray(u_snaps, dtype=float) / STEP).astype(np.int16)
    v = np.round(np.asarray(v_snaps, dtype=float) / STEP).astype(np.int16)
    grid = make_grid(u[0] * STEP, v[0] * STEP, depth, cell)
    return replace(grid, time="2020-01-01T00:00:00Z",
                   series=CurrentSeries(t0="2020-01-01T00:00:00Z", times_s=np.asarray(times, float), u=u, v=v,
                                        scale=STEP))


def blended(u, v, times, t):
    """The field at time t: linear between the bracketing snapshots, held at the ends (float64)."""
    if t <= times[0]:
        return u[0].astype(float), v[0].astype(float)
    if t >= times[-1]:
        return u[-1].astype(float), v[-1].astype(float)
    i = int(np.searchsorted(times, t, side="right")) - 1
    w = (t - times[i]) / (times[i + 1] - times[i])
    return (1 - w) * u[i].astype(float) + w * u[i + 1].astype(float), \
        (1 - w) * v[i].astype(float) + w * v[i + 1].astype(float)


def move_cost(uc, vc, water, x, y, dx, dy, neighbours, vg, cell):
    """One move at one time under the written model (8: origin's current; 16: the pieces); None if impossible."""
    ny, nx = water.shape
    if neighbours == 8:
        tx, ty = x + dx, y + dy
        if not (0 <= tx < nx and 0 <= ty < ny and water[ty, tx]):
            return None
        if dx and dy and not (water[y, tx] and water[ty, x]):
            return None
        pieces, beside = [(0, 0, math.hypot(dx, dy))], []
    else:
        pieces, beside = oracle.segment_pieces(dx, dy)
    for ox, oy in [(p[0], p[1]) for p in pieces] + beside:
        cx, cy = x + ox, y + oy
        if not (0 <= cx < nx and 0 <= cy < ny and water[cy, cx]):
            return None
    ex, ey = dx / math.hypot(dx, dy), dy / math.hypot(dx, dy)
    total = 0.0
    for ox, oy, length in pieces:
        s = oracle._speed(uc[y + oy, x + ox], vc[y + oy, x + ox], ex, ey, vg)
        if not np.isfinite(s):
            return None
        total += length * cell / s
    return total


def earliest_arrival(u, v, depth, times, start, goal, depart, neighbours, vg=SPEED, cell=1000.0):
    """Label-setting on arrival time with a binary heap: every move flown with the currents of its departure."""
    water = (depth > 0) & np.all(np.isfinite(u), axis=0)
    best = {start: depart}
    heap = [(depart, start)]
    done = set()
    while heap:
        t, node = heapq.heappop(heap)
        if node in done:
            continue
        done.add(node)
        if node == goal:
            return t - depart
        uc, vc = blended(u, v, times, t)
        for dx, dy in oracle.move_set(neighbours):
            cost = move_cost(uc, vc, water, node[0], node[1], dx, dy, neighbours, vg, cell)
            if cost is None:
                continue
            nxt = (node[0] + dx, node[1] + dy)
            if t + cost < best.get(nxt, np.inf):
                best[nxt] = t + cost
                heapq.heappush(heap, (t + cost, nxt))
    return np.inf


def moving_jet(rng, ny, nx, snapshots, ratio=1.2):
    """A jet whose axis drifts north over the snapshots, on a random background, with islands."""
    yy, xx = np.mgrid[0:ny, 0:nx]
    base_u, base_v, depth = random_field(rng, ny, nx, 0.3, SPEED, 0.06)
    us, vs = [], []
    for k in range(snapshots):
        axis = ny * (0.3 + 0.4 * k / max(snapshots - 1, 1))
        core = np.exp(-((yy - axis) / 2.5) ** 2) * ratio * SPEED
        us.append(base_u + core * np.cos(0.3 * k))
        vs.append(base_v + core * np.sin(0.3 * k))
    return np.array(us), np.array(vs), depth


def write_series_file(path, u, v, depth, times, t0="2020-01-01 00:00:00", cell=1000.0):
    """A grid-map file with u, v over time, written with netCDF4 directly."""
    nt, ny, nx = u.shape
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("time", nt)
        ds.createDimension("y", ny)
        ds.createDimension("x", nx)
        ds.createVariable("x", "f8", ("x",))[:] = np.arange(nx) * cell
        ds.createVariable("y", "f8", ("y",))[:] = np.arange(ny) * cell
        t = ds.createVariable("time", "f8", ("time",))
        t[:] = np.asarray(times) / 3600.0
        t.units = f"hours since {t0}"
        ds.createVariable("u", "f4", ("time", "y", "x"))[:] = u
        ds.createVariable("v", "f4", ("time", "y", "x"))[:] = v
        ds.createVariable("depth", "f8", ("y", "x"))[:] = depth
        ds.cell_size_m = cell
    return path


def sea(rows=24, cols=40) -> GridMap:
    """Still water 3000 m deep, 1 km cells, georeferenced at 24° N 125° E."""
    return georeference(GridMap(x=np.arange(cols) * 1000.0, y=np.arange(rows) * 1000.0, u=np.zeros((rows, cols)),
                                v=np.zeros((rows, cols)), depth=np.full((rows, cols), 3000.0), cell_size_m=1000.0),
                        24.0, 125.0)


def write_forecast(path, grid: GridMap, snapshots_u, snapshots_v, hours, issued: str | None):
    """A grid-map file of the sea's cells with u, v over time, and when it was issued, written with netCDF4."""
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("time", len(hours))
        ds.createDimension("y", grid.rows)
        ds.createDimension("x", grid.cols)
        ds.createVariable("x", "f8", ("x",))[:] = grid.x
        ds.createVariable("y", "f8", ("y",))[:] = grid.y
        t = ds.createVariable("time", "f8", ("time",))
        t[:] = hours
        t.units = "hours since 2020-01-01 00:00:00"
        ds.createVariable("u", "f4", ("time", "y", "x"))[:] = np.asarray(snapshots_u)
        ds.createVariable("v", "f4", ("time", "y", "x"))[:] = np.asarray(snapshots_v)
        ds.createVariable("depth", "f8", ("y", "x"))[:] = grid.depth
        ds.cell_size_m = 1000.0
        ds.crs = grid.crs
        if issued:
            ds.forecast_reference_time = issued
    return path


def wall(grid: GridMap) -> np.ndarray:
    """A westward current of twice the vehicle's speed over the southern three quarters of the middle columns."""
    u = np.zeros(grid.shape)
    u[:18, 14:26] = -2.0 * SPEED
    return u
