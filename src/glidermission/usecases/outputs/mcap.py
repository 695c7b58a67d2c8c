"""plan.mcap: the plan for Foxglove."""

from __future__ import annotations

from .format import Job, OutputFormat, PlanOutputs


def _jobs(out: PlanOutputs) -> list[Job]:
    from ...record.plan_mcap import write_plan_mcap

    package = out.package
    geojson = out.geojson
    return [("plan.mcap", lambda p: write_plan_mcap(package.grid, package.path, package.mission, package.start_time,
                                                    geojson, p))]


FORMAT = OutputFormat("mcap", "plan.mcap (Foxglove)", default=True, needs_mission=True, needs_crs=False,
                      files=("plan.mcap",), jobs=_jobs)
