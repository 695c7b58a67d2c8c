"""The cost of any heading: the level-set planner against scipy's Dijkstra on the 8-move graph, and `plan` on the
demo with and without refinement, each against its reference run in the same process.

    python bench/continuous.py            # 500×500 and 1000×1000
    python bench/continuous.py --quick    # 500×500 only
    python bench/continuous.py --demo     # the refinement on the demo only
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))

import oracle

from glidermission.errors import PlanningError
from glidermission.ocean.synthetic import synthetic_grid
from glidermission.plan import PlannerSpec, plan_path

SPEED = 0.3


def strong_map(n: int, ratio: float):
    """The first seed whose open-water jet with eddies (max |c| = ratio·Vg) joins two far corners on 8 moves."""
    m = max(1, n // 20)
    start, goal = (m, m), (n - 1 - m, n - 1 - m)
    for seed in range(100):
        grid = synthetic_grid(n, n, seed=seed, islands="none", ratio=ratio, speed=SPEED, keep=[start, goal])
        try:
            plan_path(grid, start, goal, SPEED, PlannerSpec(neighbours=8))
        except PlanningError:
            continue
        return grid, start, goal
    raise SystemExit(f"no connected {n}x{n} map in 100 seeds")


def levelset_against_dijkstra(n: int, ratio: float) -> None:
    """CPU seconds of each (the process's own: the machine's other load does not count), the level set's kernels
    loaded beforehand as on a second run."""
    from glidermission.plan.levelset import arrival_times

    small, s0, g0 = strong_map(60, ratio)
    with contextlib.suppress(PlanningError):
        plan_path(small, s0, g0, SPEED, PlannerSpec(algorithm="levelset"))
    grid, start, goal = strong_map(n, ratio)
    began = time.process_time()
    try:
        level = plan_path(grid, start, goal, SPEED, PlannerSpec(algorithm="levelset"))
        route = f"{level.travel_time_s / 3600:.1f} h"
    except PlanningError:
        route = "no flyable route"
    ours = time.process_time() - began
    began = time.process_time()
    front = arrival_times(grid, start, goal, SPEED, 0.0)[0][goal[1], goal[0]]
    front_s = time.process_time() - began
    began = time.process_time()
    best = oracle.solve_n(grid.u, grid.v, grid.depth, SPEED, grid.cell_size_m, start, goal, 8)
    scipy = time.process_time() - began
    print(f"| {n}x{n}, {ratio:g}·Vg | {ours:.2f} | {front_s:.2f} | {scipy:.2f} | {ours / scipy:.1f} | "
          f"{front / 3600:.1f} h | {route} | {best / 3600:.1f} h |", flush=True)


def refinement_on_the_demo(repeats: int = 9) -> None:
    from glidermission.resources import demo_mission
    from glidermission.usecases.planning import plan
    from glidermission.usecases.spec import load_mission

    spec = load_mission(demo_mission())
    off = replace(spec, planner=replace(spec.planner, refine=False))
    plan(spec), plan(off)  # the grid cached and the kernels loaded, as on a second run
    times: dict[bool, list[float]] = {True: [], False: []}
    missions = {}
    for _ in range(repeats):  # the two interleaved, so that the machine's load falls on both alike
        for refined, s in ((True, spec), (False, off)):
            began = time.perf_counter()
            missions[refined] = plan(s).mission.travel_time_s
            times[refined].append(time.perf_counter() - began)
    t_on, t_off = min(times[True]), min(times[False])
    print(f"\n`plan` on the demo (planning and travel planning, in process, best of {repeats} interleaved): refined "
          f"{t_on:.2f} s, graph route {t_off:.2f} s: refinement adds {100 * (t_on / t_off - 1):.0f} % (target: at "
          f"most 30 %); mission {missions[True] / 3600:.2f} h refined, {missions[False] / 3600:.2f} h on the graph's "
          "route")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="500×500 only")
    parser.add_argument("--demo", action="store_true", help="the refinement on the demo only")
    args = parser.parse_args()
    if args.demo:
        refinement_on_the_demo()
        return
    print("| map (jet with eddies) | levelset CPU s | its front s | scipy Dijkstra 8 moves s | levelset/scipy (target "
          "≤ 10) | front at the goal | levelset route | 8-move optimum |")
    print("|---|---|---|---|---|---|---|---|")
    for n in (500,) if args.quick else (500, 1000):
        for ratio in (1.5, 2.5):
            levelset_against_dijkstra(n, ratio)
    refinement_on_the_demo()


if __name__ == "__main__":
    main()
