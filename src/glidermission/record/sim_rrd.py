"""sim.rrd: planned vs flown track in 2-D and 3-D, depth and surfacing error over mission time."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..sim.run import SimRun
from ..travel.mission import Mission
from .plan_rrd import VERTICAL_EXAGGERATION


def write_sim_rrd(mission: Mission, run: SimRun, path: Path, replans: list[dict] | None = None) -> None:
    import rerun as rr
    import rerun.blueprint as rrb

    plan = mission.waypoints
    ox, oy = float(plan.x_m[0]), float(plan.y_m[0])

    def km(x, y, z=None):
        cols = [(np.asarray(x) - ox) / 1000.0, (np.asarray(y) - oy) / 1000.0]
        if z is not None:
            cols.append(-np.asarray(z) / 1000.0 * VERTICAL_EXAGGERATION)
        return np.stack(cols, axis=-1)

    rec = rr.RecordingStream("glidermission", recording_id=f"sim-{path.parent.name}")
    rec.save(str(path), default_blueprint=rrb.Blueprint(rrb.Horizontal(
        rrb.Spatial2DView(origin="/map", name="Planned vs flown (km)"),
        rrb.Vertical(rrb.Spatial3DView(origin="/world", name="3-D (km, depth ×20)"),
                     rrb.TimeSeriesView(origin="/series", name="Depth and surfacing error")))))
    p = mission.trajectory
    t = run.trace
    rec.log("/map/planned", rr.LineStrips2D([km(plan.x_m, plan.y_m) * [1, -1]], colors=[160, 160, 160]), static=True)
    rec.log("/map/flown", rr.LineStrips2D([km(t.x_m, t.y_m) * [1, -1]], colors=[255, 80, 50]), static=True)
    fixes = np.array([[s.x_m, s.y_m] for s in run.surfacings])
    rec.log("/map/fixes", rr.Points2D(km(fixes[:, 0], fixes[:, 1]) * [1, -1], radii=0.5, colors=[255, 210, 0]),
            static=True)
    rec.log("/world/planned", rr.LineStrips3D([km(p.x_m, p.y_m, p.z_m)], colors=[160, 160, 160]),
            static=True)
    rec.log("/world/flown", rr.LineStrips3D([km(t.x_m, t.y_m, t.z_m)], colors=[255, 80, 50]), static=True)
    for r in replans or []:  # each re-planned route appears on mission_time when it was made
        if not r["waypoints"]:
            continue
        rec.set_time("mission_time", duration=r["t_s"])
        xy = np.array([[w["x_m"], w["y_m"]] for w in r["waypoints"]])
        rec.log("/map/replanned", rr.LineStrips2D([km(xy[:, 0], xy[:, 1]) * [1, -1]], colors=[80, 200, 255]))
    rec.reset_time()
    times = rr.TimeColumn("mission_time", duration=t.t_s)
    rec.send_columns("/world/vehicle", indexes=[times],
                     columns=rr.Points3D.columns(positions=km(t.x_m, t.y_m, t.z_m)).partition([1] * len(t.t_s)))
    rec.send_columns("/series/depth_m", indexes=[times], columns=rr.Scalars.columns(scalars=t.z_m))
    rec.send_columns("/series/surfacing_error_m",
                     indexes=[rr.TimeColumn("mission_time", duration=[s.t_s for s in run.surfacings])],
                     columns=rr.Scalars.columns(scalars=[s.error_m for s in run.surfacings]))
    rec.flush(timeout_sec=30)
    rec.disconnect()
