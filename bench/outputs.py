"""Writing every output format for a 1000×1000 map: time and size.

Plans a georeferenced strong-current 1000×1000 map once, then times `write_package` for all formats
against writing plan.json alone with its grid (the reference, in the same process), and reports each file's size.
Targets: all formats in under 3 s, all files together under 50 MB.

    python bench/outputs.py
"""

from __future__ import annotations

import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from planners import reachable_map  # noqa: E402

from glidermission.export.plan_json import PlanPackage  # noqa: E402
from glidermission.ocean.spec import EnvironmentSpec  # noqa: E402
from glidermission.ocean.synthetic import georeference  # noqa: E402
from glidermission.plan import PlannerSpec, plan_path  # noqa: E402
from glidermission.travel import GlideSettings, plan_mission  # noqa: E402
from glidermission.usecases.planning import write_package  # noqa: E402
from glidermission.usecases.spec import FORMATS  # noqa: E402


def main() -> None:
    grid, start, goal = reachable_map(1000, 1000)
    grid = georeference(grid, 25.0, 130.0)
    glide = GlideSettings(speed_mps=0.3)
    path = plan_path(grid, start, goal, 0.3, PlannerSpec("astar"))
    mission = plan_mission(grid, path, glide)
    package = PlanPackage(grid=grid, path=path, mission=mission, start_cell=start, goal_cell=goal,
                          start_time=datetime(2024, 1, 1, tzinfo=UTC), vehicle=glide, planner=PlannerSpec(),
                          environment=EnvironmentSpec())
    with tempfile.TemporaryDirectory() as tmp:
        began = time.perf_counter()
        write_package(package, ("json",), Path(tmp) / "ref")
        reference = time.perf_counter() - began
        began = time.perf_counter()
        files = write_package(package, FORMATS, Path(tmp) / "all")
        elapsed = time.perf_counter() - began
        total = 0
        print(f"1000x1000 map, path of {len(path.cells)} cells, {len(mission.waypoints)} waypoints")
        for f in files:
            size = f.stat().st_size
            total += size
            print(f"  {f.name:18s} {size / 1e6:8.2f} MB")
    print(f"all formats: {elapsed:.2f} s ({elapsed / reference:.1f}x plan.json and grid.nc alone, {reference:.2f} s); "
          f"{total / 1e6:.1f} MB in all (targets: < 3 s, < 50 MB)")


if __name__ == "__main__":
    main()
