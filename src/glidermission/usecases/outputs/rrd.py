"""plan.rrd: the plan for Rerun."""

from __future__ import annotations

from .format import Job, OutputFormat, PlanOutputs


def _jobs(out: PlanOutputs) -> list[Job]:
    from ...record.plan_rrd import write_plan_rrd

    package = out.package
    return [("plan.rrd", lambda p: write_plan_rrd(package.grid, package.path, package.mission, p, package.zones))]


FORMAT = OutputFormat("rrd", "plan.rrd (Rerun)", default=True, needs_mission=True, needs_crs=False,
                      files=("plan.rrd",), jobs=_jobs)
