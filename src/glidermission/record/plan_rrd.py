"""plan.rrd: the plan for the Rerun viewer, with a default layout of map, 3-D, geographic and time views."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..ocean.gridmap import GridMap
from ..plan.cellpath import CellPath
from ..travel.mission import Mission
from .colors import ramp
from .foxglove import subsample
from .snapshots import mission_snapshots

VERTICAL_EXAGGERATION = 20.0  # the 3-D view's depth scale, so kilometres of water show beside 100s of km
ARROWS_ACROSS = 100
MESH_ACROSS = 200


def blueprint():
    import rerun.blueprint as rrb

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Spatial2DView(origin="/map", name="Map (cells)"),
                         rrb.MapView(origin="/geo", name="Geographic")),
            rrb.Vertical(rrb.Spatial3DView(origin="/world", name="3-D (km, depth ×20)"),
                         rrb.TimeSeriesView(origin="/series", name="Depth and speed over ground")),
        ),
        collapse_panels=True,
    )


def _world(x_m: np.ndarray, y_m: np.ndarray, depth_m: np.ndarray, ox: float, oy: float) -> np.ndarray:
    """3-D view coordinates: km east/north of the start, up positive, depth exaggerated."""
    return np.stack([(x_m - ox) / 1000.0, (y_m - oy) / 1000.0, -depth_m / 1000.0 * VERTICAL_EXAGGERATION], axis=-1)


def bathymetry_mesh(grid, ox: float, oy: float):
    import rerun as rr

    rows, cols = subsample(grid.shape, MESH_ACROSS)
    depth = np.where(grid.water, grid.depth, 0.0)[np.ix_(rows, cols)]
    gx, gy = np.meshgrid(grid.x[cols], grid.y[rows])
    vertices = _world(gx.ravel(), gy.ravel(), depth.ravel(), ox, oy)
    ny, nx = depth.shape
    idx = np.arange(ny * nx).reshape(ny, nx)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    triangles = np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)])
    shade = np.where(depth.ravel() > 0, depth.ravel(), np.nan)
    deepest = float(np.nanmax(shade)) if np.isfinite(shade).any() else 1.0
    return rr.Mesh3D(vertex_positions=vertices, triangle_indices=triangles,
                     vertex_colors=ramp(deepest - shade, 0.0, deepest))


def write_plan_rrd(grid: GridMap, cell_path: CellPath, mission: Mission, path: Path) -> None:
    import rerun as rr

    w = mission.waypoints
    t = mission.trajectory
    ox, oy = float(w.x_m[0]), float(w.y_m[0])
    rec = rr.RecordingStream("glidermission", recording_id=f"plan-{path.parent.name}")
    rec.save(str(path), default_blueprint=blueprint())

    # 2-D map in cell units, north up: image row 0 is the northernmost grid row
    to_px = lambda cx, cy: np.stack([cx + 0.5, grid.rows - 1 - cy + 0.5], axis=-1)  # noqa: E731
    rows, cols = subsample(grid.shape, ARROWS_ACROSS)
    cc, rr_ = np.meshgrid(cols, rows)
    step = max(1, int(np.ceil(max(grid.shape) / ARROWS_ACROSS)))
    k = 0.8 * step / max(grid.max_current(), 1e-9)
    keep = grid.water[rr_, cc].ravel()
    snapshots = mission_snapshots(grid, cell_path)
    changing = len(snapshots) > 1
    for offset, u, v in snapshots:  # with changing currents each snapshot appears at its time on mission_time
        if changing:
            rec.set_time("mission_time", duration=offset)
        speed = np.where(grid.water, np.hypot(u, v), np.nan)
        rec.log("/map/speed", rr.Image(ramp(speed[::-1], 0.0, grid.max_current())), static=not changing)
        su, sv = u[rr_, cc].ravel(), v[rr_, cc].ravel()
        rec.log("/map/currents", rr.Arrows2D(origins=to_px(cc.ravel(), rr_.ravel())[keep],
                                             vectors=np.stack([su, -sv], axis=-1)[keep] * k, colors=[200, 220, 255]),
                static=not changing)
    if changing:
        rec.reset_time()
    su, sv = grid.u[rr_, cc].ravel(), grid.v[rr_, cc].ravel()
    cells = cell_path.cells
    rec.log("/map/route", rr.LineStrips2D([to_px(cells[:, 0], cells[:, 1])], colors=[255, 80, 80]), static=True)
    wx = (w.x_m - grid.x[0]) / grid.cell_size_m
    wy = (w.y_m - grid.y[0]) / grid.cell_size_m
    rec.log("/map/waypoints", rr.Points2D(to_px(wx, wy), radii=0.6, colors=[255, 210, 0]), static=True)

    # 3-D: seabed, sawtooth, waypoints, surface current arrows
    rec.log("/world/seabed", bathymetry_mesh(grid, ox, oy), static=True)
    rec.log("/world/trajectory", rr.LineStrips3D([_world(t.x_m, t.y_m, t.z_m, ox, oy)], colors=[40, 220, 90]),
            static=True)
    rec.log("/world/waypoints", rr.Points3D(_world(w.x_m, w.y_m, np.zeros(len(w)), ox, oy), radii=0.3,
                                            colors=[255, 210, 0]), static=True)
    gx, gy = grid.x[cc].ravel(), grid.y[rr_].ravel()
    origins = _world(gx, gy, np.zeros(gx.size), ox, oy)[keep]
    scale = step * grid.cell_size_m / 1000.0 * 0.8 / max(grid.max_current(), 1e-9)
    rec.log("/world/currents", rr.Arrows3D(origins=origins, vectors=np.stack([su, sv, 0 * su], -1)[keep] * scale,
                                           colors=[120, 160, 255]), static=True)

    # geographic
    rec.log("/geo/route", rr.GeoLineStrings(lat_lon=[np.stack([w.lat, w.lon], -1)], colors=[255, 80, 80]),
            static=True)
    rec.log("/geo/waypoints", rr.GeoPoints(lat_lon=np.stack([w.lat, w.lon], -1), radii=rr.Radius.ui_points(5.0),
                                           colors=[255, 210, 0]), static=True)

    # along the mission_time timeline: the vehicle on the sawtooth, its depth and speed over ground
    times = rr.TimeColumn("mission_time", duration=t.t_s)
    rec.send_columns("/world/vehicle", indexes=[times],
                     columns=rr.Points3D.columns(positions=_world(t.x_m, t.y_m, t.z_m, ox, oy)).partition(
                         [1] * len(t.t_s)))
    rec.send_columns("/series/depth_m", indexes=[times], columns=rr.Scalars.columns(scalars=t.z_m))
    dt = np.diff(t.t_s)
    sog = np.hypot(np.diff(t.x_m), np.diff(t.y_m)) / np.where(dt > 0, dt, np.inf)
    rec.send_columns("/series/speed_over_ground_mps", indexes=[rr.TimeColumn("mission_time", duration=t.t_s[:-1])],
                     columns=rr.Scalars.columns(scalars=sog))
    rec.flush(timeout_sec=30)
    rec.disconnect()
