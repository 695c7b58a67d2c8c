"""sim.rrd: a simulated run in the sea it was flown in, laid out to be read when the file opens.

The map shows the truth's currents and land (and the forecast's, as a second layer, when they differ), the planned
route, the flown track, the fixes, each surfacing's miss as a segment from planned to actual, and the events as
labelled markers. The 3-D view has the sea floor under the planned and flown sawtooth and the vehicle on the
timeline. The plots span the whole run: depth (deeper is lower), surfacing miss, speed over ground, current at
the vehicle.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..ocean.flow import FlowField
from ..ocean.gridmap import GridMap
from ..ocean.sample import currents_along
from ..sim.replanner import Replan
from ..sim.run import SimRun
from ..travel.mission import Mission
from .rrd_scene import (
    SERIES_COLORS,
    Frame,
    cycles_at,
    frame_for,
    log_sea,
    log_vehicle,
    log_zones,
    panels,
    plot,
    sea_view,
    seafloor,
)

EVENT_COLOR = [255, 60, 60]


def blueprint(frame: Frame, differs: bool, x_m: np.ndarray, y_m: np.ndarray):
    """The layout sim.rrd opens with; the planned surfacings (`x_m`, `y_m`) frame the 3-D view."""
    import rerun.blueprint as rrb

    name = "Planned vs flown (km from the start, north up; truth's currents" + (
        ", forecast's under /map/forecast)" if differs else ")")
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial2DView(origin="/map", name=name),
            rrb.Vertical(
                sea_view(frame, x_m, y_m),
                rrb.Grid(plot("/series/depth", "Depth (m, deeper is lower)"),
                         plot("/series/miss", "Surfacing miss (m)"),
                         plot("/series/speed_over_ground", "Speed over ground (m/s)"),
                         plot("/series/current", "Current at the vehicle (m/s)"), grid_columns=2),
                row_shares=[3, 2]),
            column_shares=[1, 1]),
        *panels(),
    )


def _surface(flow: FlowField) -> tuple[np.ndarray, np.ndarray]:
    """The truth's surface currents at the start, in m/s."""
    return flow.u[0, 0] * flow.scale, flow.v[0, 0] * flow.scale


def write_sim_rrd(mission: Mission, run: SimRun, truth: FlowField, forecast: GridMap, path: Path,
                  replans: Sequence[Replan] = (), zones: tuple = ()) -> None:
    """sim.rrd: the run as flown, beside the plan, its no-go zones and the sea it was flown in."""
    import rerun as rr

    plan = mission.waypoints
    t = run.trace
    p = mission.trajectory
    depth = np.where(truth.depth > 0, truth.depth, -1.0)
    frame = frame_for(truth.x0, truth.y0, truth.cell, depth, (float(plan.x_m[0]), float(plan.y_m[0])))
    u, v = _surface(truth)
    fu, fv = np.where(forecast.water, forecast.u, np.nan), np.where(forecast.water, forecast.v, np.nan)
    differs = forecast.shape != depth.shape or not (np.allclose(np.nan_to_num(u), np.nan_to_num(fu), atol=1e-4)
                                                    and np.allclose(np.nan_to_num(v), np.nan_to_num(fv), atol=1e-4))
    top = float(np.nanmax(np.hypot(u, v))) if np.isfinite(u).any() else 1.0
    rec = rr.RecordingStream("glidermission", recording_id=f"sim-{path.parent.name}")
    rec.save(str(path), default_blueprint=blueprint(frame, differs, plan.x_m, plan.y_m))

    log_sea(rec, "/map/truth", frame, truth.x0, truth.y0, truth.cell, u, v, depth, top)
    if differs and forecast.shape == depth.shape:
        log_sea(rec, "/map/forecast", frame, truth.x0, truth.y0, truth.cell, fu, fv,
                np.where(forecast.water, forecast.depth, -1.0), top)
    log_zones(rec, frame, mission.crs, zones, False)
    rec.log("/map/planned", rr.LineStrips2D([frame.plane(plan.x_m, plan.y_m)], colors=[200, 200, 200]), static=True)
    rec.log("/map/flown", rr.LineStrips2D([frame.plane(t.x_m, t.y_m)], colors=[255, 80, 50]), static=True)
    s = run.surfacings
    fixes_t = np.array([f.t_s for f in s])
    actual = np.array([[f.x_m, f.y_m] for f in s])
    planned = np.array([f.planned_xy for f in s])
    up = np.array([f.surfaced for f in s])
    rec.log("/map/fixes", rr.Points2D(frame.plane(actual[up, 0], actual[up, 1]), radii=rr.Radius.ui_points(3.5),
                                      colors=[255, 210, 0]), static=True)
    if not up.all():  # the tops of the yos between surfacings: no fix there, the vehicle dead reckons
        rec.log("/map/yo_tops", rr.Points2D(frame.plane(actual[~up, 0], actual[~up, 1]),
                                            radii=rr.Radius.ui_points(2.0), colors=[0, 140, 255]), static=True)
    rec.log("/map/misses", rr.LineStrips2D([np.stack([frame.plane(*planned[k]), frame.plane(*actual[k])])
                                            for k in range(len(s))], colors=[255, 140, 0],
                                           radii=rr.Radius.ui_points(1.5)), static=True)
    for k, event in enumerate(run.events):
        rec.log(f"/map/events/{k}", rr.Points2D(frame.plane(event.x_m, event.y_m)[None], labels=event.message,
                                                 colors=EVENT_COLOR, radii=rr.Radius.ui_points(7.0),
                                                 show_labels=True), static=True)
    for r in replans:  # each re-planned route appears when it was made, on both timelines
        if r.mission is None:
            continue
        w = r.mission.waypoints
        rec.set_time("mission_time", duration=r.t_s)
        rec.set_time("cycle", sequence=int(cycles_at([r.t_s], fixes_t[1:])[0]))
        rec.log("/map/replanned", rr.LineStrips2D([frame.plane(w.x_m, w.y_m)], colors=[80, 200, 255]))
        fix = frame.plane(r.fix[0], r.fix[1])[None]
        rec.log(f"/map/events/replan_{r.t_s:.0f}", rr.Points2D(fix, labels=f"re-planned: {r.reason or 'new route'}",
                                                                colors=[80, 200, 255], show_labels=True))
    rec.reset_time()

    rec.log("/world/seabed", seafloor(frame, truth.x0, truth.y0, truth.cell, depth), static=True)
    rec.log("/world/planned", rr.LineStrips3D([frame.world(p.x_m, p.y_m, p.z_m)], colors=[200, 200, 200]),
            static=True)
    rec.log("/world/flown", rr.LineStrips3D([frame.world(t.x_m, t.y_m, t.z_m)], colors=[255, 80, 50]), static=True)

    cycle = cycles_at(t.t_s, fixes_t[1:])
    indexes = [rr.TimeColumn("mission_time", duration=t.t_s), rr.TimeColumn("cycle", sequence=cycle)]
    log_vehicle(rec, frame, indexes, t.x_m, t.y_m, t.z_m)
    rec.log("/series/depth", rr.SeriesLines(names="depth below the surface (m, shown negative)",
                                            colors=list(SERIES_COLORS.depth)), static=True)
    rec.send_columns("/series/depth", indexes=indexes, columns=rr.Scalars.columns(scalars=-t.z_m))
    rec.log("/series/miss", rr.SeriesPoints(names="distance from where its command was to surface (m)",
                                            markers="circle", colors=list(SERIES_COLORS.miss)),
            static=True)
    rec.send_columns("/series/miss", indexes=[rr.TimeColumn("mission_time", duration=fixes_t),
                                              rr.TimeColumn("cycle", sequence=np.arange(len(s)))],
                     columns=rr.Scalars.columns(scalars=[f.error_m for f in s]))
    dt = np.diff(t.t_s)
    sog = np.hypot(np.diff(t.x_m), np.diff(t.y_m)) / np.where(dt > 0, dt, np.inf)
    rec.log("/series/speed_over_ground", rr.SeriesLines(names="speed over ground (m/s)",
                                                        colors=list(SERIES_COLORS.speed_over_ground)), static=True)
    rec.send_columns("/series/speed_over_ground", indexes=[rr.TimeColumn("mission_time", duration=t.t_s[:-1]),
                                                           rr.TimeColumn("cycle", sequence=cycle[:-1])],
                     columns=rr.Scalars.columns(scalars=sog))
    here = currents_along(truth.u, truth.v, truth.times_s, truth.depths_m, truth.x0, truth.y0, truth.cell,
                          t.x_m, t.y_m, t.z_m, t.t_s, truth.scale)
    rec.log("/series/current", rr.SeriesLines(names="current speed at the vehicle (m/s)",
                                              colors=list(SERIES_COLORS.current)), static=True)
    rec.send_columns("/series/current", indexes=indexes, columns=rr.Scalars.columns(scalars=np.hypot(*here.T)))
    rec.flush(timeout_sec=30)
    rec.disconnect()
