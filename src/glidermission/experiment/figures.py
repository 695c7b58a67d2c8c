"""The experiment's figures, drawn with matplotlib (imported here only)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .results import MODES, PlanningTime, Table1Row, TravelTime


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def planning_time(rows: tuple[PlanningTime, ...], path: Path) -> None:
    """Figure 11: planning time of each planner against scipy's Dijkstra, per map."""
    plt = _pyplot()
    cells = [r.cells for r in rows]
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for label, key, style in (("improved A*", "astar", "o-"),
                              ("neural grid, the paper's synchronous update", "neural_paper", "^-"),
                              ("neural grid, sweeps (default)", "neural", "s-"),
                              ("scipy Dijkstra (reference)", "scipy", "k--")):
        spreads = [getattr(r, key) for r in rows]
        med = np.array([p.median_s for p in spreads]) * 1e3
        lo = med - np.array([p.min_s for p in spreads]) * 1e3
        hi = np.array([p.max_s for p in spreads]) * 1e3 - med
        ax.errorbar(cells, med, yerr=[lo, hi], fmt=style, capsize=3, label=label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("map cells")
    ax.set_ylabel("planning time (ms)")
    ax.set_title("Planning time on the paper's ten maps (Figure 11)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=110)
    plt.close(fig)


def travel_time(rows: tuple[TravelTime, ...], path: Path) -> None:
    """Figure 12: travel time per map in the three current modes."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 4.5))
    x = np.arange(len(rows))
    for i, mode in enumerate(MODES):
        times = [r.mode(mode).astar_s for r in rows]
        hours = [np.nan if t is None else t / 3600 for t in times]
        ax.bar(x + (i - 1) * 0.27, hours, width=0.27, label=mode)
    ax.set_xticks(x, [r.map for r in rows], rotation=30)
    ax.set_ylabel("travel time (h)")
    ax.set_title("Travel time per map and current mode, 8 moves (astar = neural)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=110)
    plt.close(fig)


def table1_routes(grid, rows: tuple[Table1Row, ...], path: Path) -> None:
    """Plan view: land, current arrows with a scale, both planners' routes, start and goal labelled, and where a
    traditional route cannot go on."""
    from matplotlib.patches import Patch

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(10, 5.6))
    land = ~grid.water
    ax.imshow(np.where(land, 1.0, np.nan), origin="lower", cmap="Greys", vmin=0, vmax=1.4)
    yy, xx = np.mgrid[0:grid.rows, 0:grid.cols]
    arrows = ax.quiver(xx, yy, np.where(land, np.nan, grid.u), np.where(land, np.nan, grid.v), color="steelblue",
                       alpha=0.7, scale=4, scale_units="inches", width=0.003)
    ax.quiverkey(arrows, 0.08, -0.1, 0.5, "0.5 m/s", labelpos="E", coordinates="axes")
    handles = [Patch(facecolor="0.7", label="island (land)")]
    for i, r in enumerate(rows):
        imp = np.array(r.improved_cells)
        tra = np.array(r.traditional_cells)
        style = "-" if r.traditional_feasible else ":"
        ax.plot(tra[:, 0], tra[:, 1], "c" + style, marker="h", ms=4, lw=1.5,
                label="traditional A*" if i == 0 else None)
        if not r.traditional_feasible:
            x, y = tra[r.traditional_infeasible_step]
            ax.plot([x], [y], "rx", ms=12, mew=3, label="traditional A*: cannot go on" if i == 0 else None)
        ax.plot(imp[:, 0], imp[:, 1], "m-o", ms=3, label="improved A*" if i == 0 else None)
        for (cx, cy), word in ((imp[0], "start"), (imp[-1], "goal")):
            ax.annotate(f"{word} {i + 1}\n({cx},{cy})", (cx, cy), textcoords="offset points", xytext=(6, 6),
                        fontsize=8, color="black", bbox={"boxstyle": "round", "fc": "white", "alpha": 0.8})
        ax.plot([imp[0, 0]], [imp[0, 1]], "ko", ms=6)
        ax.plot([imp[-1, 0]], [imp[-1, 1]], "k*", ms=10)
    ax.set_title("Table 1 routes over the strong-current 18x38 map (dotted: a traditional route the currents block)")
    ax.set_xlabel("x (column)")
    ax.set_ylabel("y (row)")
    ax.legend(handles=handles + ax.get_legend_handles_labels()[0], loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=110)
    plt.close(fig)


def _profile(ax, grid, mission, title: str) -> None:
    """Depth (down) against distance flown over the ground, with the seabed under the track."""
    t = mission.trajectory
    along = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(t.x_m), np.diff(t.y_m)))]) / 1000
    col, row = grid.cells_at(t.x_m, t.y_m)
    seabed = grid.depth[row, col]
    bottom = max(float(np.nanmax(seabed)), float(t.z_m.max())) * 1.05
    ax.fill_between(along, seabed, bottom, color="saddlebrown", alpha=0.5, step="mid", label="seabed under the track")
    ax.plot(along, t.z_m, color="green", lw=0.8, label="glide (sawtooth)")
    w = mission.waypoints
    marks = np.interp(w.eta_s, t.t_s, along)
    ax.plot(marks, np.zeros(len(w)), "*", color="limegreen", ms=6, label="surfacing waypoints")
    ax.plot([marks[0]], [0], "bo", ms=7, label="start")
    ax.plot([marks[-1]], [0], "b*", ms=11, label="goal")
    ax.set_ylim(bottom, -40)
    ax.set_xlabel("distance over the ground (km)")
    ax.set_ylabel("depth (m, down)")
    ax.set_title(title)
    ax.legend(fontsize=7, loc="lower right")


def sawtooth(grid, mission, bank_grid, bank_mission, bank_depth_m: float, path: Path) -> None:
    """Figure 13: the plan view, and the sawtooth as depth against distance on the map and with a shallow bank."""
    plt = _pyplot()
    fig, (top, middle, low) = plt.subplots(3, 1, figsize=(10, 11), gridspec_kw={"height_ratios": [1.2, 1, 1]})
    land = ~grid.water
    extent = [(grid.x[0] - grid.x[0]) / 1000, (grid.x[-1] - grid.x[0]) / 1000, 0, (grid.y[-1] - grid.y[0]) / 1000]
    top.imshow(np.where(land, 1.0, np.nan), origin="lower", cmap="Greys", vmin=0, vmax=1.4, extent=extent)
    shallow = np.where(bank_grid.water & (bank_grid.depth < grid.depth), bank_grid.depth, np.nan)
    bank = top.imshow(shallow, origin="lower", cmap="YlOrBr_r", extent=extent, alpha=0.8)
    fig.colorbar(bank, ax=top, label="the added bank's depth (m)", shrink=0.8)
    x0, y0 = grid.x[0], grid.y[0]
    for m, style, label in ((mission, "g-", "glide track"), (bank_mission, "m--", "glide track with the bank")):
        top.plot((m.trajectory.x_m - x0) / 1000, (m.trajectory.y_m - y0) / 1000, style, lw=0.9, label=label)
    w = mission.waypoints
    top.plot((w.x_m - x0) / 1000, (w.y_m - y0) / 1000, "*", color="limegreen", ms=6, label="surfacing waypoints")
    for k, word, marker in ((0, "start", "bo"), (-1, "goal", "b*")):
        top.plot([(w.x_m[k] - x0) / 1000], [(w.y_m[k] - y0) / 1000], marker, ms=9)
        top.annotate(word, ((w.x_m[k] - x0) / 1000, (w.y_m[k] - y0) / 1000), textcoords="offset points",
                     xytext=(6, 6), fontsize=9, bbox={"boxstyle": "round", "fc": "white", "alpha": 0.8})
    top.set_xlabel("x (km)")
    top.set_ylabel("y (km)")
    top.set_title("The 71x158 map: the neural grid's route and its glide (plan view)")
    top.legend(fontsize=7, loc="lower left")
    floor = float(grid.depth[grid.water].min())
    _profile(middle, grid, mission, f"As the paper's map: {len(w)} waypoints; the seabed, {floor:.0f} m or deeper, "
             "never cuts a dive")
    _profile(low, bank_grid, bank_mission, f"With a {bank_depth_m:.0f} m bank across the route: "
             f"{len(bank_mission.waypoints)} waypoints, dives follow the seabed")
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=110)
    plt.close(fig)

