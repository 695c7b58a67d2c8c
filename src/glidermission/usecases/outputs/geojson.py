"""plan.geojson: route, waypoints and deepest points for any GIS viewer."""

from __future__ import annotations

from .format import Job, OutputFormat, PlanOutputs


def _jobs(out: PlanOutputs) -> list[Job]:
    from ...files import dumps

    text = dumps(out.geojson) + "\n"
    return [("plan.geojson", lambda p: p.write_text(text, encoding="utf-8"))]


FORMAT = OutputFormat("geojson", "plan.geojson", default=True, needs_mission=True, needs_crs=False,
                      files=("plan.geojson",), jobs=_jobs)
