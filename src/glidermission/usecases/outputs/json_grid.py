"""plan.json and the grid it was planned on (grid.nc): the plan folder's codec, written for every plan."""

from __future__ import annotations

from .format import Job, OutputFormat, PlanOutputs


def _jobs(out: PlanOutputs) -> list[Job]:
    from ...export.plan_json import GRID_FILE, PLAN_FILE, plan_document
    from ...files import dumps
    from ...ocean.gridfile import save_grid

    text = dumps(plan_document(out.package)) + "\n"
    return [(PLAN_FILE, lambda p: p.write_text(text, encoding="utf-8")),
            (GRID_FILE, lambda p: save_grid(out.package.grid, p))]


FORMAT = OutputFormat("json", "plan.json and grid.nc", default=True, needs_mission=False, needs_crs=False,
                      files=("plan.json", "grid.nc"), jobs=_jobs)
