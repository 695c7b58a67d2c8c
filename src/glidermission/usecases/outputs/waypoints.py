"""mission.waypoints: the MAVLink mission as QGC WPL 110 (MAVProxy, QGroundControl, Mission Planner)."""

from __future__ import annotations

from .format import Job, OutputFormat, PlanOutputs


def _jobs(out: PlanOutputs) -> list[Job]:
    from ...export.mission_files import waypoints_text

    text = waypoints_text(out.items)
    return [("mission.waypoints", lambda p: p.write_text(text, encoding="utf-8"))]


FORMAT = OutputFormat("waypoints", "mission.waypoints (QGC WPL 110)", default=True, needs_mission=True,
                      needs_crs=False, files=("mission.waypoints",), jobs=_jobs)
