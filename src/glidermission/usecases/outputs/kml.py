"""plan.kml: the mission for Google Earth and the pilots' GIS."""

from __future__ import annotations

from .format import Job, OutputFormat, PlanOutputs


def _jobs(out: PlanOutputs) -> list[Job]:
    from ...export.glider_files import kml_document

    text = kml_document(out.package.mission, out.package.start_time, out.package.zones)
    return [("plan.kml", lambda p: p.write_text(text, encoding="utf-8"))]


FORMAT = OutputFormat("kml", "plan.kml", default=False, needs_mission=True, needs_crs=True, files=("plan.kml",),
                      jobs=_jobs)
