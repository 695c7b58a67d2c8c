"""64 members of a 500×500 strong-current map planned on the local dask cluster against the same members planned
one after the other in this process (the reference, same run). Target: a speed-up of at least 1.6× on 2 cores.

Each member is the same sea with its own smooth current error (σ = 0.1 m/s); each task plans the route and cuts it
into glide cycles, as `glidermission ensemble` does.

    python bench/ensemble.py [--members 64]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from planners import SPEED, reachable_map  # noqa: E402

from glidermission.plan import PlannerSpec  # noqa: E402
from glidermission.travel import GlideSettings  # noqa: E402
from glidermission.usecases.ensemble import plan_member  # noqa: E402
from glidermission.usecases.ensemble_members import perturbed  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--members", type=int, default=64)
    args = parser.parse_args()
    from distributed import Client, LocalCluster

    base, start, goal = reachable_map(500, 500)
    grids = [perturbed(base, 0.1, seed) for seed in range(args.members)]
    glide, planner = GlideSettings(speed_mps=SPEED), PlannerSpec()
    plan_member(grids[0], 0, start, goal, ("", 0.0), planner, glide)  # load the compiled kernels here too
    began = time.perf_counter()
    serial = [plan_member(g, i, start, goal, ("", 0.0), planner, glide)[0] for i, g in enumerate(grids)]
    serial_s = time.perf_counter() - began
    workers = os.cpu_count() or 1
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        client.run(lambda: plan_member(grids[0], 0, start, goal, ("", 0.0), planner, glide))  # warm the workers
        began = time.perf_counter()
        scattered = client.scatter(grids, broadcast=True)
        futures = [client.submit(plan_member, g, i, start, goal, ("", 0.0), planner, glide, pure=False)
                   for i, g in enumerate(scattered)]
        parallel = [f.result()[0] for f in futures]
        parallel_s = time.perf_counter() - began
    same = all(a.travel_time_s == b.travel_time_s for a, b in zip(serial, parallel))
    used = len({r.worker for r in parallel})
    print(f"{args.members} members of 500x500: serial {serial_s:.1f} s, local cluster of {workers} processes "
          f"{parallel_s:.1f} s (scatter included) on {used} workers: speed-up {serial_s / parallel_s:.2f}x "
          f"(target: >= 1.6x on 2 cores); same travel times: {same}")


if __name__ == "__main__":
    main()
