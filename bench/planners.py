"""Planner speed on the paper's map sizes and on large strong-current maps, for 8, 16 and 32 moves.

For each map and move set: astar, neural and astar-distance runtimes (grid in memory to path), scipy's
Dijkstra on the same edge model and move set (graph build + solve) in the same process, and the ratios to
it. The large maps are a jet with eddies and many islands, and a jet with eddies in open water (max|Vc| =
2.5·Vg on both). Then the peak memory of `glidermission plan` on the 2000×2000 map with 32 moves, run as a
user would.

    python bench/planners.py            # all sizes
    python bench/planners.py --quick    # skip 2000×2000
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))

import oracle

from glidermission.errors import PlanningError
from glidermission.ocean import write_grid
from glidermission.ocean.synthetic import synthetic_grid
from glidermission.plan import PlannerSpec, plan_path

PAPER = [(14, 25), (18, 38), (19, 34), (21, 47), (32, 70), (46, 104), (47, 104), (70, 156), (71, 158), (106, 237)]
LARGE = [(500, 500), (1000, 1000), (2000, 2000)]
SPEED = 0.3


def corners(rows: int, cols: int) -> tuple[tuple[int, int], tuple[int, int]]:
    m = max(1, min(rows, cols) // 20)
    return (m, m), (cols - 1 - m, rows - 1 - m)


def scipy_reference(grid, start, goal, neighbours: int) -> float:
    began = time.perf_counter()
    oracle.solve_n(grid.u, grid.v, grid.depth, SPEED, grid.cell_size_m, start, goal, neighbours)
    return time.perf_counter() - began


def reachable_map(rows: int, cols: int, islands: str = "many"):
    """The first seed whose strong-current map connects the two far corners with 8 moves (a jet can be a wall)."""
    start, goal = corners(rows, cols)
    for seed in range(100):
        grid = synthetic_grid(rows, cols, seed=seed, islands=islands, ratio=2.5, speed=SPEED, keep=[start, goal])
        try:
            plan_path(grid, start, goal, SPEED, PlannerSpec("astar"))
        except PlanningError:
            continue
        return grid, start, goal
    raise SystemExit(f"no connected {rows}x{cols} map in 100 seeds")


def run(rows: int, cols: int, neighbours: int, islands: str = "many", scipy: bool = True) -> dict:
    grid, start, goal = reachable_map(rows, cols, islands)
    row = {"map": f"{rows}x{cols}" + ("" if islands == "many" else " open")}
    repeats = 3 if rows < 1000 else 1
    for algorithm in ("astar", "neural", "astar-distance"):
        spec = PlannerSpec(algorithm, neighbours=neighbours)
        row[algorithm] = min(plan_path(grid, start, goal, SPEED, spec).runtime_s for _ in range(repeats))
    row["expanded"] = plan_path(grid, start, goal, SPEED, PlannerSpec("astar", neighbours=neighbours)).expanded / \
        grid.water.sum()
    row["scipy"] = min(scipy_reference(grid, start, goal, neighbours) for _ in range(repeats)) if scipy else None
    return row


PEAK_PROBE = """
import re, runpy, sys
sys.argv = ["glidermission", *sys.argv[1:]]
try:
    runpy.run_module("glidermission", run_name="__main__")
finally:
    status = open("/proc/self/status").read()
    print("VmHWM", re.search(r"VmHWM:\\s+(\\d+)", status).group(1), file=sys.stderr)
"""


def peak_memory_of_plan(rows: int, cols: int, neighbours: int) -> float:
    """Peak resident memory (MB) of the plan command, read by the child itself (VmHWM)."""
    grid, start, goal = reachable_map(rows, cols)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "big.nc"
        write_grid(grid, path)
        done = subprocess.run([sys.executable, "-c", PEAK_PROBE, "plan", "--grid", str(path),
                               "--start-cell", f"{start[0]},{start[1]}", "--goal-cell", f"{goal[0]},{goal[1]}",
                               "--speed", str(SPEED), "--neighbours", str(neighbours), "--out",
                               str(Path(tmp) / "out"), "--formats", "json"],
                              capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(done.stderr)
    return int(done.stderr.split("VmHWM")[-1].split()[0]) / 1024.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="skip the 2000×2000 map")
    args = parser.parse_args()
    cases = [(rows, cols, n, "many") for n in (8, 16, 32) for rows, cols in PAPER[::3] + LARGE[:2]]
    cases += [(1000, 1000, n, "none") for n in (8, 16, 32)]
    if not args.quick:
        cases.append((2000, 2000, 8, "many"))
    print("| map | moves | astar s | neural s | astar-distance s | scipy Dijkstra s | astar/scipy | neural/scipy "
          "| astar expanded |")
    print("|---|---|---|---|---|---|---|---|---|")
    for rows, cols, n, islands in cases:
        r = run(rows, cols, n, islands)
        print(f"| {r['map']} | {n} | {r['astar']:.4f} | {r['neural']:.4f} | {r['astar-distance']:.4f} | "
              f"{r['scipy']:.4f} | {r['astar'] / r['scipy']:.2f} | {r['neural'] / r['scipy']:.2f} | "
              f"{100 * r['expanded']:.0f} % |", flush=True)
    if not args.quick:
        print(f"\npeak memory of `glidermission plan` on 2000x2000 with 32 moves: "
              f"{peak_memory_of_plan(2000, 2000, 32):.0f} MB (target: under 2048 MB)")


if __name__ == "__main__":
    main()
