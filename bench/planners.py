"""Planner speed on the paper's map sizes and on large strong-current maps with islands.

For each map: astar, neural and astar-distance runtimes (grid in memory to path), scipy's Dijkstra on
the same edge model (graph build + solve) in the same process, and the ratios to it. Then the peak
memory of `glidermission plan` on the 2000×2000 map, run as a user would.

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


def scipy_reference(grid, start, goal) -> float:
    began = time.perf_counter()
    oracle.solve(grid.u, grid.v, grid.depth, SPEED, grid.cell_size_m, start, goal)
    return time.perf_counter() - began


def reachable_map(rows: int, cols: int):
    """The first seed whose strong-current map connects the two far corners (a strong jet can be a wall)."""
    start, goal = corners(rows, cols)
    for seed in range(100):
        grid = synthetic_grid(rows, cols, seed=seed, islands="many", ratio=2.5, speed=SPEED, keep=[start, goal])
        try:
            plan_path(grid, start, goal, SPEED, PlannerSpec("astar"))
        except PlanningError:
            continue
        return grid, start, goal
    raise SystemExit(f"no connected {rows}x{cols} map in 100 seeds")


def run(rows: int, cols: int) -> dict:
    grid, start, goal = reachable_map(rows, cols)
    row = {"map": f"{rows}x{cols}"}
    for algorithm in ("astar", "neural", "astar-distance"):
        spec = PlannerSpec(algorithm)
        best = min(plan_path(grid, start, goal, SPEED, spec).runtime_s for _ in range(3 if rows < 1000 else 1))
        row[algorithm] = best
    row["scipy"] = min(scipy_reference(grid, start, goal) for _ in range(3 if rows < 1000 else 1))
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


def peak_memory_of_plan(rows: int, cols: int) -> float:
    """Peak resident memory (MB) of the plan command, read by the child itself (VmHWM)."""
    grid, start, goal = reachable_map(rows, cols)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "big.nc"
        write_grid(grid, path)
        done = subprocess.run([sys.executable, "-c", PEAK_PROBE, "plan", "--grid", str(path),
                               "--start-cell", f"{start[0]},{start[1]}", "--goal-cell", f"{goal[0]},{goal[1]}",
                               "--speed", str(SPEED), "--out", str(Path(tmp) / "out"), "--formats", "json"],
                              capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(done.stderr)
    return int(done.stderr.split("VmHWM")[-1].split()[0]) / 1024.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="skip the 2000×2000 map")
    args = parser.parse_args()
    sizes = PAPER + (LARGE[:2] if args.quick else LARGE)
    print("| map | astar s | neural s | astar-distance s | scipy Dijkstra s | astar/scipy | neural/scipy |")
    print("|---|---|---|---|---|---|---|")
    for rows, cols in sizes:
        r = run(rows, cols)
        print(f"| {r['map']} | {r['astar']:.4f} | {r['neural']:.4f} | {r['astar-distance']:.4f} | "
              f"{r['scipy']:.4f} | {r['astar'] / r['scipy']:.2f} | {r['neural'] / r['scipy']:.2f} |", flush=True)
    if not args.quick:
        print(f"\npeak memory of `glidermission plan` on 2000x2000: {peak_memory_of_plan(2000, 2000):.0f} MB "
              "(target: under 1536 MB)")


if __name__ == "__main__":
    main()
