"""The time-dependent A* on a 1000×1000 strong-current map with 24 snapshots, against scipy's static Dijkstra.

The jet and the eddies drift over the 24 snapshots (6 h apart); the reference is scipy's Dijkstra on the
departure snapshot alone (graph build + solve), in the same process. Target: time-dependent astar ≤ 2×.

    python bench/time_varying.py
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).parent))

import oracle  # noqa: E402
from planners import SPEED, reachable_map  # noqa: E402

from glidermission.ocean.series import CurrentSeries, pack  # noqa: E402
from glidermission.plan import PlannerSpec, plan_path  # noqa: E402

SNAPSHOTS = 24
STEP_S = 6 * 3600.0


def drifting(grid, snapshots: int):
    """The map's currents under a strength wave that travels east over the snapshots (0.5× to 1×)."""
    ny, nx = grid.shape
    phase = np.arange(nx)[None, :] / nx
    u = np.empty((snapshots, ny, nx), dtype=np.int16)
    v = np.empty_like(u)
    for k in range(snapshots):
        factor = 0.75 + 0.25 * np.cos(2 * np.pi * (k / snapshots - phase))
        u[k] = pack(np.where(grid.water, grid.u * factor, np.nan), "u")
        v[k] = pack(np.where(grid.water, grid.v * factor, np.nan), "v")
    series = CurrentSeries(t0="2024-01-01T00:00:00Z", times_s=np.arange(snapshots) * STEP_S, u=u, v=v)
    first_u, first_v = series.snapshot(0)
    return replace(grid, u=first_u, v=first_v, time=series.t0, series=series)


def main() -> None:
    grid, start, goal = reachable_map(1000, 1000)
    grid = drifting(grid, SNAPSHOTS)
    spec = PlannerSpec("astar")
    plan_path(grid, start, goal, SPEED, spec)  # loads the kernels
    began = time.perf_counter()
    path = plan_path(grid, start, goal, SPEED, spec, depart_s=3 * 3600.0)
    elapsed = time.perf_counter() - began
    static = replace(grid, series=None)
    began = time.perf_counter()
    oracle.solve(static.u, static.v, static.depth, SPEED, grid.cell_size_m, start, goal)
    reference = time.perf_counter() - began
    print(f"1000x1000, {SNAPSHOTS} snapshots {STEP_S / 3600:.0f} h apart, departing between the first two: "
          f"time-dependent astar {path.runtime_s:.3f} s (with the FIFO check {elapsed:.3f} s), "
          f"{path.expanded / grid.water.sum() * 100:.0f} % of the cells expanded; scipy's static Dijkstra on the "
          f"departure snapshot {reference:.3f} s; astar/scipy {path.runtime_s / reference:.2f} (target: ≤ 2)")
    f = path.fifo
    print(f"travel {path.travel_time_s / 3600:.1f} h; FIFO {'holds' if f.holds else 'fails'} on "
          f"{f.violations} of {f.moves_checked} moves checked at {f.times_checked} times")


if __name__ == "__main__":
    main()
