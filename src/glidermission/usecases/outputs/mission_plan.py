"""mission.plan: the MAVLink mission as QGroundControl's plan file."""

from __future__ import annotations

from .format import Job, OutputFormat, PlanOutputs


def _jobs(out: PlanOutputs) -> list[Job]:
    from ...export.mission_files import plan_file
    from ...files import dumps

    text = dumps(plan_file(out.items, out.package.mission.glide.speed_mps, out.package.zones)) + "\n"
    return [("mission.plan", lambda p: p.write_text(text, encoding="utf-8"))]


FORMAT = OutputFormat("plan", "mission.plan (QGroundControl)", default=True, needs_mission=True, needs_crs=False,
                      files=("mission.plan",), jobs=_jobs)
