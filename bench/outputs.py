"""Writing every output format for a 1000×1000 map: time and size.

Plans a georeferenced strong-current 1000×1000 map once, then times `write_outputs` for all formats
against writing plan.json alone (the reference, in the same process), and reports each file's size.
Targets: all formats in under 3 s, all files together under 50 MB.

    python bench/outputs.py
"""

from __future__ import annotations

import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from planners import reachable_map  # noqa: E402

from glidermission.ocean.synthetic import georeference  # noqa: E402
from glidermission.pipeline import PlanResult, write_outputs  # noqa: E402
from glidermission.plan import plan_path  # noqa: E402
from glidermission.settings import FORMATS, Settings  # noqa: E402
from glidermission.travel import GlideSettings, plan_mission  # noqa: E402


def main() -> None:
    grid, start, goal = reachable_map(1000, 1000)
    grid = georeference(grid, 25.0, 130.0)
    settings = Settings(speed_mps=0.3)
    path = plan_path(grid, start, goal, 0.3, "astar")
    mission = plan_mission(grid, path, GlideSettings(speed_mps=0.3))
    result = PlanResult(settings=settings, grid=grid, start=start, goal=goal, path=path, mission=mission)
    with tempfile.TemporaryDirectory() as tmp:
        began = time.perf_counter()
        write_outputs(replace(result, settings=replace(settings, formats=("json",))), Path(tmp) / "ref")
        reference = time.perf_counter() - began
        began = time.perf_counter()
        files = write_outputs(replace(result, settings=replace(settings, formats=FORMATS)), Path(tmp) / "all")
        elapsed = time.perf_counter() - began
        total = 0
        print(f"1000x1000 map, path of {len(path.cells)} cells, {len(mission.waypoints)} waypoints")
        for f in files:
            size = f.stat().st_size
            total += size
            print(f"  {f.name:18s} {size / 1e6:8.2f} MB")
    print(f"all formats: {elapsed:.2f} s ({elapsed / reference:.1f}x plan.json alone, {reference:.2f} s); "
          f"{total / 1e6:.1f} MB in all (targets: < 3 s, < 50 MB)")


if __name__ == "__main__":
    main()
