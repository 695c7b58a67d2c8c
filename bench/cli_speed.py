"""How long the everyday command takes: `glidermission plan` on the bundled demo, warm.

Each command runs as its own process (as a user runs it), after one run that fills the caches (numba's compiled
kernels, the grid cache); the figures are the medians of seven: wall time, and CPU time (user + system, of the
command and of any process it started and waited for). The commands take turns, one run each per round, so that
a machine that speeds up or slows down during the run moves the reference and the commands alike. The reference,
measured in the same run, is `python -c "import numpy, xarray"`. Goal: the demo plan within 3× its CPU.

    python bench/cli_speed.py
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

RUNS = 7


def timed(args: list[str], env: dict[str, str], cwd: str) -> tuple[float, float]:
    """(wall s, CPU s) of one run."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    began = time.perf_counter()
    subprocess.run(args, env=env, cwd=cwd, capture_output=True, check=True)
    wall = time.perf_counter() - began
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, GLIDERMISSION_CACHE=os.path.join(tmp, "cache"))
        env.pop("PYTHONDONTWRITEBYTECODE", None)  # as on a user's machine: compiled modules are kept between runs
        tool = [sys.executable, "-m", "glidermission"]
        rows = [("import numpy, xarray (reference)", [sys.executable, "-c", "import numpy, xarray"], env),
                ("python -c pass", [sys.executable, "-c", "pass"], env),
                ("glidermission --help", [*tool, "--help"], env),
                ("plan, all formats", [*tool, "plan"], env),
                ("plan --formats json", [*tool, "plan", "--formats", "json"], env),
                ("plan, all formats but rrd", [*tool, "plan", "--formats", "json,geojson,waypoints,plan,mcap"], env),
                ("plan, all formats, no grid cache", [*tool, "plan"], dict(env, GLIDERMISSION_CACHE="off"))]
        for _, args, environment in rows:  # warm
            subprocess.run(args, env=environment, cwd=tmp, capture_output=True, check=True)
        runs: list[list[tuple[float, float]]] = [[] for _ in rows]
        for round_ in range(RUNS):
            print(f"round {round_ + 1} of {RUNS}", file=sys.stderr, flush=True)
            for measured, (_, args, environment) in zip(runs, rows):
                measured.append(timed(args, environment, tmp))
        reference = statistics.median(cpu for _, cpu in runs[0])
        print(f"{'command':36s} {'wall s':>8s} {'CPU s':>8s} {'CPU × reference':>16s}")
        for (label, _, _), measured in zip(rows, runs):
            wall = statistics.median(w for w, _ in measured)
            cpu = statistics.median(c for _, c in measured)
            print(f"{label:36s} {wall:8.3f} {cpu:8.3f} {cpu / reference:16.2f}", flush=True)


if __name__ == "__main__":
    main()
