"""The experiment's figures, drawn with matplotlib (imported here only)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def planning_time(rows: list[dict[str, Any]], path: Path) -> None:
    plt = _pyplot()
    cells = [r["cells"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for label, key, style in (("improved A*", "astar", "o-"), ("neural grid", "neural", "s-"),
                              ("scipy Dijkstra (reference)", "scipy", "k--")):
        med = np.array([r[f"{key}_median_s"] for r in rows]) * 1e3
        lo = med - np.array([r[f"{key}_min_s"] for r in rows]) * 1e3
        hi = np.array([r[f"{key}_max_s"] for r in rows]) * 1e3 - med
        ax.errorbar(cells, med, yerr=[lo, hi], fmt=style, capsize=3, label=label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("map cells")
    ax.set_ylabel("planning time (ms)")
    ax.set_title("Planning time on the paper's ten maps")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=110)
    plt.close(fig)


def travel_time(rows: list[dict[str, Any]], path: Path) -> None:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 4.5))
    x = np.arange(len(rows))
    for i, mode in enumerate(("strong", "middle", "weak")):
        hours = [np.nan if r[mode]["astar_s"] is None else r[mode]["astar_s"] / 3600 for r in rows]
        ax.bar(x + (i - 1) * 0.27, hours, width=0.27, label=mode)
    ax.set_xticks(x, [r["map"] for r in rows], rotation=30)
    ax.set_ylabel("travel time (h)")
    ax.set_title("Travel time per map and current mode (astar = neural)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=110)
    plt.close(fig)


def table1_routes(grid, rows: list[dict[str, Any]], path: Path) -> None:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 5))
    land = ~grid.water
    ax.imshow(np.where(land, 1.0, np.nan), origin="lower", cmap="Greys", vmin=0, vmax=1)
    yy, xx = np.mgrid[0:grid.rows, 0:grid.cols]
    ax.quiver(xx, yy, np.where(land, np.nan, grid.u), np.where(land, np.nan, grid.v), color="steelblue", alpha=0.7)
    for i, r in enumerate(rows):
        imp = np.array(r["improved_cells"])
        tra = np.array(r["traditional_cells"])
        ax.plot(tra[:, 0], tra[:, 1], "c-h", ms=4, label="traditional A*" if i == 0 else None)
        ax.plot(imp[:, 0], imp[:, 1], "m-o", ms=3, label="improved A*" if i == 0 else None)
    ax.set_title("Table 1 routes over the strong-current 18x38 map")
    ax.set_xlabel("x (column)")
    ax.set_ylabel("y (row)")
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=110)
    plt.close(fig)


def sawtooth(grid, mission, path: Path) -> None:
    plt = _pyplot()
    fig = plt.figure(figsize=(9, 6))
    ax = fig.add_subplot(projection="3d")
    t = mission.trajectory
    w = mission.waypoints
    x0, y0 = grid.x[0], grid.y[0]
    ax.plot((t.x_m - x0) / 1000, (t.y_m - y0) / 1000, -t.z_m, color="green", lw=0.8, label="trajectory")
    ax.scatter((w.x_m - x0) / 1000, (w.y_m - y0) / 1000, np.zeros(len(w)), color="limegreen", marker="*", s=25,
               label="waypoints")
    ax.scatter([(w.x_m[0] - x0) / 1000], [(w.y_m[0] - y0) / 1000], [0], color="blue", marker="o", s=40,
               label="start")
    ax.scatter([(w.x_m[-1] - x0) / 1000], [(w.y_m[-1] - y0) / 1000], [0], color="blue", marker="*", s=80,
               label="goal")
    ax.set_xlabel("x (km)")
    ax.set_ylabel("y (km)")
    ax.set_zlabel("depth (m)")
    ax.set_title("Glide trajectory on the 71x158 map")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=110)
    plt.close(fig)
