"""plan.rrd: the plan for Rerun, written by the recording process when there is one (record.rrd_worker)."""

from __future__ import annotations

from .format import Job, OutputFormat, PlanOutputs


def _jobs(out: PlanOutputs) -> list[Job]:
    writer = out.rrd_writer
    if writer is None:
        from ...record.plan_rrd import write_plan_rrd as writer
    package = out.package
    return [("plan.rrd", lambda p: writer(package.grid, package.path, package.mission, p, package.zones))]


FORMAT = OutputFormat("rrd", "plan.rrd (Rerun)", default=True, needs_mission=True, needs_crs=False,
                      files=("plan.rrd",), jobs=_jobs)
