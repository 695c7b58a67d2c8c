"""plan.rrd: the plan for the Rerun viewer, laid out to be read when the file opens.

Views: the map (current speed, arrows, land, route, waypoints; km from the start, north up), the geographic map
framed on the route, the 3-D sea (shaded sea floor, sawtooth, the vehicle on the timeline) and the plots over the
whole mission: depth (deeper is lower) and speed over ground. Timelines: `mission_time` and `cycle` (one step per
glide cycle).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..ocean.gridmap import GridMap
from ..plan.cellpath import CellPath
from ..plan.zone_files import Zone
from ..travel.mission import Mission
from .rrd_scene import (
    SERIES_COLORS,
    Frame,
    cycles_at,
    frame_for,
    log_coast,
    log_sea,
    log_vehicle,
    log_zones,
    map_zoom,
    panels,
    plot,
    sea_view,
    seafloor,
)
from .snapshots import currents_of, mission_snapshots

WAYPOINT_COLOR = [255, 210, 0]
YO_COLOR = [0, 140, 255]  # a yo's top underwater, apart from the surfacings
ROUTE_COLOR = [255, 80, 80]


def labelled(x_m: np.ndarray, y_m: np.ndarray, most: int = 9) -> np.ndarray:
    """The waypoints whose labels are drawn: the start, the goal and those nearest to evenly spaced distances
    along the route between (spaced by index, labels pile up where the cycles are short)."""
    along = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x_m), np.diff(y_m)))])
    marks = np.linspace(0.0, along[-1], min(len(along), most))
    return np.unique(np.abs(along[None, :] - marks[:, None]).argmin(axis=1))


def blueprint(frame: Frame, zoom: float | None, x_m: np.ndarray, y_m: np.ndarray):
    """The layout plan.rrd opens with; the route's surfacings (`x_m`, `y_m`) frame the 3-D view."""
    import rerun.blueprint as rrb

    name = "Geographic (framed on the route; labels on hover)"
    geographic = [rrb.MapView(origin="/geo", name=name, zoom=zoom)] if zoom else []
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Spatial2DView(origin="/map", name="Map (km from the start, north up)"), *geographic),
            rrb.Vertical(
                sea_view(frame, x_m, y_m),
                plot("/series/depth", "Depth (m, deeper is lower)"),
                plot("/series/speed_over_ground", "Speed over ground (m/s)"),
                row_shares=[3, 2, 2]),
            column_shares=[1, 1]),
        *panels(),
    )


def write_plan_rrd(grid: GridMap, cell_path: CellPath, mission: Mission, path: Path,
                   zones: tuple[Zone, ...] = ()) -> None:
    """plan.rrd: the currents, route, waypoints, shallows, no-go zones, filled currents and the flown sawtooth for
    Rerun."""
    import rerun as rr

    w = mission.waypoints
    t = mission.trajectory
    x0, y0, cell = float(grid.x[0]), float(grid.y[0]), grid.cell_size_m
    depth = np.where(grid.water, grid.depth, -1.0)
    frame = frame_for(x0, y0, cell, depth, (float(w.x_m[0]), float(w.y_m[0])))
    zoom = map_zoom(w.lat, w.lon) if w.lat is not None else None
    rec = rr.RecordingStream("glidermission", recording_id=f"plan-{path.parent.name}")
    rec.save(str(path), default_blueprint=blueprint(frame, zoom, w.x_m, w.y_m))

    snapshots = mission_snapshots(grid, cell_path)
    changing, strongest = len(snapshots) > 1, grid.max_current
    for offset, snapshot in snapshots:  # with changing currents each snapshot appears at its time on both timelines
        if changing:
            rec.set_time("mission_time", duration=offset)
            rec.set_time("cycle", sequence=int(cycles_at([offset], w.eta_s[1:])[0]))
        log_sea(rec, "/map/sea", frame, x0, y0, cell, *currents_of(grid, snapshot), depth, strongest,
                static=not changing)
    if changing:
        rec.reset_time()
    log_coast(rec, "/map/coast", frame, x0, y0, cell, grid.water, grid.glidable, grid.filled, grid.nogo)
    log_zones(rec, frame, grid.crs, zones, zoom is not None)
    cells = cell_path.cells
    rec.log("/map/route", rr.LineStrips2D([frame.plane(x0 + cells[:, 0] * cell, y0 + cells[:, 1] * cell)],
                                          colors=ROUTE_COLOR), static=True)
    labels = [f"WP{k} {'start' if k == 0 else 'goal' if k == len(w) - 1 else f'{w.kind[k]}, {w.dive_depth_m[k]:.0f} m'}"
              for k in range(len(w))]
    xy = frame.plane(w.x_m, w.y_m)
    up = w.surfaced
    colours = np.where(up[:, None], WAYPOINT_COLOR, YO_COLOR).astype(np.uint8)
    rec.log("/map/waypoints", rr.Points2D(xy, radii=rr.Radius.ui_points(4.0), colors=colours, labels=labels,
                                          show_labels=False), static=True)
    rec.log("/map/surfacings", rr.Points2D(xy[up], radii=rr.Radius.ui_points(6.0), colors=WAYPOINT_COLOR,
                                           labels=[labels[k] for k in np.flatnonzero(up)], show_labels=False),
            static=True)
    shown = labelled(w.x_m, w.y_m)  # every label would cover the map: start, goal and a few between, the rest on hover
    rec.log("/map/labels", rr.Points2D(xy[shown], radii=rr.Radius.ui_points(4.0), colors=WAYPOINT_COLOR,
                                       labels=[labels[k] for k in shown], show_labels=True), static=True)

    rec.log("/world/seabed", seafloor(frame, x0, y0, cell, depth), static=True)
    rec.log("/world/trajectory", rr.LineStrips3D([frame.world(t.x_m, t.y_m, t.z_m)], colors=[40, 220, 90]),
            static=True)
    tops = np.where(up, 0.0, mission.glide.climb_depth_m)
    rec.log("/world/waypoints", rr.Points3D(frame.world(w.x_m, w.y_m, tops), radii=rr.Radius.ui_points(4.0),
                                            colors=colours), static=True)

    if zoom is not None:  # geometry draws without map tiles too; labels through the annotation context
        rec.log("/geo", rr.AnnotationContext([(k, labels[k], WAYPOINT_COLOR) for k in range(len(w))]), static=True)
        rec.log("/geo/route", rr.GeoLineStrings(lat_lon=[np.stack([w.lat, w.lon], -1)], colors=ROUTE_COLOR,
                                                radii=rr.Radius.ui_points(2.0)), static=True)
        rec.log("/geo/waypoints", rr.GeoPoints(lat_lon=np.stack([w.lat, w.lon], -1), radii=rr.Radius.ui_points(3.0),
                                               colors=WAYPOINT_COLOR, class_ids=np.arange(len(w))), static=True)

    # along mission_time and cycle: the vehicle on the sawtooth, its depth and speed over ground
    cycle = cycles_at(t.t_s, w.eta_s[1:])
    indexes = [rr.TimeColumn("mission_time", duration=t.t_s), rr.TimeColumn("cycle", sequence=cycle)]
    log_vehicle(rec, frame, indexes, t.x_m, t.y_m, t.z_m)
    rec.log("/series/depth", rr.SeriesLines(names="depth below the surface (m, shown negative)",
                                            colors=list(SERIES_COLORS.depth)), static=True)
    rec.send_columns("/series/depth", indexes=indexes, columns=rr.Scalars.columns(scalars=-t.z_m))
    dt = np.diff(t.t_s)
    sog = np.hypot(np.diff(t.x_m), np.diff(t.y_m)) / np.where(dt > 0, dt, np.inf)
    rec.log("/series/speed_over_ground", rr.SeriesLines(names="speed over ground (m/s)",
                                                        colors=list(SERIES_COLORS.speed_over_ground)), static=True)
    rec.send_columns("/series/speed_over_ground",
                     indexes=[rr.TimeColumn("mission_time", duration=t.t_s[:-1]),
                              rr.TimeColumn("cycle", sequence=cycle[:-1])],
                     columns=rr.Scalars.columns(scalars=sog))
    rec.flush(timeout_sec=30)
    rec.disconnect()
