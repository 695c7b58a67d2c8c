"""How long the everyday command takes: `glidermission plan` on the bundled demo, warm.

Each command runs as its own process (as a user runs it), after one run that fills the caches (numba's compiled
kernels, the grid cache); the figure is the median of five. The reference, measured in the same run, is
`python -c pass`: the interpreter's own start. Goal: the demo plan within 1.5 s.

    python bench/cli_speed.py
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time

RUNS = 5


def timed(args: list[str], env: dict[str, str], cwd: str) -> float:
    spent = []
    subprocess.run(args, env=env, cwd=cwd, capture_output=True, check=True)  # warm
    for _ in range(RUNS):
        began = time.perf_counter()
        subprocess.run(args, env=env, cwd=cwd, capture_output=True, check=True)
        spent.append(time.perf_counter() - began)
    return statistics.median(spent)


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, GLIDERMISSION_CACHE=os.path.join(tmp, "cache"))
        env.pop("PYTHONDONTWRITEBYTECODE", None)  # as on a user's machine: compiled modules are kept between runs
        tool = [sys.executable, "-m", "glidermission"]
        rows = [("python -c pass (reference)", [sys.executable, "-c", "pass"], env),
                ("glidermission --help", [*tool, "--help"], env),
                ("plan, all formats", [*tool, "plan"], env),
                ("plan --formats json", [*tool, "plan", "--formats", "json"], env),
                ("plan, all formats but rrd", [*tool, "plan", "--formats", "json,geojson,waypoints,plan,mcap"], env),
                ("plan, all formats, no grid cache", [*tool, "plan"], dict(env, GLIDERMISSION_CACHE="off"))]
        reference = None
        print(f"{'command':36s} {'median s':>9s} {'× python':>9s}")
        for label, args, environment in rows:
            seconds = timed(args, environment, tmp)
            reference = reference or seconds
            print(f"{label:36s} {seconds:9.3f} {seconds / reference:9.1f}")


if __name__ == "__main__":
    main()
