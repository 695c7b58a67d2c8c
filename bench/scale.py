"""An ocean-basin crossing at 1 km: 5 000 × 5 000 cells (25 M), a jet with eddies at 2.5·Vg, corner to corner.

`glidermission plan` is run as a user would, on a grid-map file, with 8 moves and with 32 moves refined, each with
coarse-to-fine off (the exact search) and on (the default at this size); each run reads its own peak resident
memory (VmHWM) and plan.json gives the planner's time. The reference, measured in the
same run in its own process (so that its memory is not counted against the plan), is scipy's Dijkstra on the same
8-move graph (the paper's edge model, written here from the equations with vectorised numpy): graph build + solve.

Then a month-long mission's forecast: 240 hourly snapshots over 2 000 × 2 000 cells (a strength wave drifting over
a jet at 1.5·Vg), planned with --time-varying as a user would (32 moves, refined): its peak memory against the
series' own packed size (the snapshots are read lazily from a scratch file).

    python bench/scale.py [--size 5000] [--work DIR]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

SPEED = 0.3
PEAK_PROBE = """
import re, runpy, sys
sys.argv = ["glidermission", *sys.argv[1:]]
try:
    runpy.run_module("glidermission", run_name="__main__")
finally:
    print("VmHWM", re.search(r"VmHWM:\\s+(\\d+)", open("/proc/self/status").read()).group(1), file=sys.stderr)
"""
MOVES = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]


def corners(n: int) -> tuple[tuple[int, int], tuple[int, int]]:
    m = n // 20
    return (m, m), (n - 1 - m, n - 1 - m)


def write_map(n: int, path: Path) -> None:
    from glidermission.ocean import write_grid
    from glidermission.ocean.synthetic import synthetic_grid

    start, goal = corners(n)
    write_grid(synthetic_grid(n, n, seed=0, islands="none", ratio=2.5, speed=SPEED, keep=[start, goal]), path)


def write_series_map(n: int, snapshots: int, path: Path) -> None:
    from dataclasses import replace

    from glidermission.ocean import write_grid
    from glidermission.ocean.series import CurrentSeries, pack
    from glidermission.ocean.synthetic import synthetic_grid

    start, goal = corners(n)
    grid = synthetic_grid(n, n, seed=0, islands="none", ratio=1.5, speed=SPEED, keep=[start, goal])
    phase = np.arange(n)[None, :] / n
    u = np.empty((snapshots, n, n), dtype=np.int16)
    v = np.empty_like(u)
    for k in range(snapshots):
        factor = 0.75 + 0.25 * np.cos(2 * np.pi * (k / 48 - phase))
        u[k], v[k] = pack(grid.u * factor, "u"), pack(grid.v * factor, "v")
    series = CurrentSeries(t0="2024-01-01T00:00:00Z", times_s=np.arange(snapshots) * 3600.0, u=u, v=v)
    first_u, first_v = series.snapshot(0)
    write_grid(replace(grid, u=first_u, v=first_v, time=series.t0, series=series), path)


def scipy_reference(path: Path, n: int) -> tuple[float, float, float]:
    """(graph build s, solve s, optimum s): the 8-move graph in CSR, built row by row from (cells × moves) arrays."""
    import netCDF4
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    with netCDF4.Dataset(path) as ds:
        ds.set_auto_mask(False)
        u, v, depth = (np.asarray(ds[name][:], dtype=np.float64) for name in ("u", "v", "depth"))
    start, goal = corners(n)
    began = time.perf_counter()
    water = (depth >= 20.0) & np.isfinite(u) & np.isfinite(v)
    ny, nx = water.shape
    pad = np.pad(water, 1, constant_values=False)
    cell = 1000.0
    weights = np.empty((ny * nx, len(MOVES)))
    allowed = np.empty((ny * nx, len(MOVES)), dtype=bool)
    for k, (dx, dy) in enumerate(MOVES):
        ok = water & pad[1 + dy:1 + dy + ny, 1 + dx:1 + dx + nx]
        if dx and dy:  # a diagonal needs both cells beside it
            ok &= pad[1:1 + ny, 1 + dx:1 + dx + nx] & pad[1 + dy:1 + dy + ny, 1:1 + nx]
        length = np.hypot(dx, dy)
        along = (u * dx + v * dy) / length
        disc = along * along - (u * u + v * v) + SPEED * SPEED
        ground = along + np.sqrt(np.maximum(disc, 0.0))
        ok &= (disc >= 0.0) & (ground > 1e-9)
        weights[:, k] = (cell * length / np.where(ok, ground, 1.0)).ravel()
        allowed[:, k] = ok.ravel()
    indptr = np.zeros(ny * nx + 1, dtype=np.int64)
    np.cumsum(allowed.sum(axis=1), out=indptr[1:])
    steps = np.array([dy * nx + dx for dx, dy in MOVES], dtype=np.int32)
    targets = (np.arange(ny * nx, dtype=np.int32)[:, None] + steps[None, :])[allowed]
    graph = csr_matrix((weights[allowed], targets, indptr), shape=(ny * nx, ny * nx))
    del weights, allowed, targets
    built = time.perf_counter()
    best = dijkstra(graph, directed=True, indices=start[1] * nx + start[0])[goal[1] * nx + goal[0]]
    return built - began, time.perf_counter() - built, float(best)


def plan(path: Path, n: int, out: Path, neighbours: int, refine: str, coarse: str, *more: str
         ) -> tuple[float, float, float, float]:
    """(planner s, peak MB, travel time s, whole command s) of `glidermission plan` on the grid file."""
    start, goal = corners(n)
    began = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", PEAK_PROBE, "plan", "--grid", str(path), "--start-cell",
                           f"{start[0]},{start[1]}", "--goal-cell", f"{goal[0]},{goal[1]}", "--speed", str(SPEED),
                           "--neighbours", str(neighbours), "--refine", refine, "--coarse-to-fine", coarse,
                           "--out", str(out), "--formats", "json", *more], capture_output=True, text=True)
    whole = time.perf_counter() - began
    if done.returncode != 0:
        raise SystemExit(done.stderr)
    doc = json.loads((out / "plan.json").read_text())
    peak = int(done.stderr.split("VmHWM")[-1].split()[0]) / 1024.0
    return float(doc["planner"]["runtime_s"]), peak, float(doc["travel_time_s"]), whole


REFERENCE = ("import sys; sys.path.insert(0, {here!r}); import scale; "
             "print(*scale.scipy_reference(scale.Path({path!r}), {n}))")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--size", type=int, default=5000, help="cells a side (default 5000: 25 M cells)")
    parser.add_argument("--work", type=Path, help="folder for the grid file (kept; default a temporary one)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        work = args.work or Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        path = work / f"basin{args.size}.nc"
        if not path.exists():
            write_map(args.size, path)
        code = REFERENCE.format(here=str(Path(__file__).parent), path=str(path), n=args.size)
        build, solve, best = map(float, subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                                                       text=True).stdout.split())
        reference = build + solve
        print(f"{args.size} x {args.size} cells, 1 km: scipy Dijkstra, 8 moves: build {build:.1f} s + solve "
              f"{solve:.1f} s = {reference:.1f} s, optimum {best / 86400:.2f} d")
        for neighbours, refine in ((8, "off"), (32, "on")):
            exact = None
            for coarse in ("off", "on"):
                runtime, peak, travel, whole = plan(path, args.size, work / f"out{neighbours}{coarse}", neighbours,
                                                    refine, coarse)
                parts = [f"planner {runtime:.1f} s = {runtime / reference:.2f}x scipy (8 moves)"]
                if neighbours == 8:
                    parts.append(f"{100 * (travel / best - 1):+.4f} % against scipy")
                if exact is not None:
                    parts.append(f"{100 * (travel / exact[1] - 1):+.4f} % against the exact search, "
                                 f"{exact[0] / runtime:.1f}x faster")
                parts += [f"peak {peak:.0f} MB", f"{travel / 86400:.2f} d", f"whole command {whole:.0f} s"]
                print(f"plan, {neighbours} moves, refine {refine}, coarse-to-fine {coarse}: {'; '.join(parts)}",
                      flush=True)
                exact = exact or (runtime, travel)
        series = work / "forecast2000x240.nc"
        if not series.exists():
            write_series_map(2000, 240, series)
        runtime, peak, travel, whole = plan(series, 2000, work / "outseries", 32, "on", "auto", "--time-varying")
        packed = 240 * 2000 * 2000 * 4 / 1e6  # int16 u and v
        print(f"2000 x 2000 cells, 240 hourly snapshots, --time-varying, 32 moves refined: planner {runtime:.1f} s; "
              f"peak {peak:.0f} MB = {peak / packed:.2f}x the series' {packed:.0f} MB packed (read lazily); "
              f"{travel / 86400:.2f} d; whole command {whole:.0f} s", flush=True)


if __name__ == "__main__":
    main()
