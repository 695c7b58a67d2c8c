"""ensemble.png: the arrival distribution per departure, and every member's route on the map."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .ensemble_results import EnsembleResult


def figure(result: EnsembleResult, path: Path) -> None:
    """The distribution of travel times per departure, and every member's route at the best one."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5))
    departures = result.summary.departures
    for d in departures:
        values = sorted(r.travel_time_s / 3600 for r in result.runs if r.depart_utc == d.depart_utc and r.feasible)
        if values:
            ax1.step(values, np.arange(1, len(values) + 1) / len(values), where="post", label=d.depart_utc[:16])
    ax1.set_xlabel("travel time (h)")
    ax1.set_ylabel("share of members arrived")
    ax1.set_title("Arrival over the ensemble")
    ax1.grid(alpha=0.3)
    if len(departures) <= 12:
        ax1.legend(fontsize=7)
    grid = result.members[0].grid
    ax2.imshow(np.where(grid.water, np.nan, 1.0), origin="lower", cmap="Greys", vmin=0, vmax=1)
    best = result.summary.best_departure
    for r in result.runs:
        if r.feasible and r.depart_utc == best:
            ax2.plot(r.cells[:, 0], r.cells[:, 1], lw=0.8, alpha=0.6)
    if result.robust is not None:
        w = result.robust.mission.waypoints
        ax2.plot((w.x_m - grid.x[0]) / grid.cell_size_m, (w.y_m - grid.y[0]) / grid.cell_size_m, "k-", lw=2,
                 label=f"most robust: {result.robust.name}")
        ax2.legend(fontsize=8)
    ax2.plot(*result.start, "go")
    ax2.plot(*result.goal, "r*", ms=12)
    ax2.set_title(f"Every member's route (departure {best[:16] if best else '—'})")
    ax2.set_xlabel("x (column)")
    ax2.set_ylabel("y (row)")
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=100)
    plt.close(fig)
