"""report.md: the experiment's tables, with the machine and versions they came from."""

from __future__ import annotations

from typing import Any


def _h(seconds: float | None) -> str:
    return "—" if seconds is None else f"{seconds / 3600:.2f} h"


def _gain(base: float | None, other: float | None) -> str:
    if other is None:
        return "—"
    if base is None:
        return "feasible only here"
    return f"{100 * (other - base) / base:+.1f} %"


def markdown(r: dict[str, Any]) -> str:
    m = r["machine"]
    lines = ["# The paper's experiments on glidermission's maps", "",
             f"glidermission {m['glidermission']}, Python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, "
             f"numba {m['numba']} on {m['platform']} ({m['cpus']} CPUs). Regenerate with "
             "`glidermission experiment paper --out DIR`.", "",
             "The maps are the paper's sizes, start and goal cells and vehicle speeds (section 4.3.1) on synthetic "
             "strong-current fields (`missions/paper/`), not the paper's OSCAR fields, so absolute travel times "
             "differ from its figures; the comparisons are the point.", "",
             "## Planning time (Figure 11)", "",
             f"Grid in memory to path, median of {r['repeats']} runs (min–max), and scipy's Dijkstra on the same "
             "graph (graph build + solve).", "",
             "| map | cells | astar ms | neural ms | scipy Dijkstra ms | astar/scipy | neural/scipy |",
             "|---|---|---|---|---|---|---|"]
    for row in r["planning_time"]:
        a, n, s = row["astar_median_s"], row["neural_median_s"], row["scipy_median_s"]
        lines.append(f"| {row['map']} | {row['cells']} | {a * 1e3:.2f} ({row['astar_min_s'] * 1e3:.2f}–"
                     f"{row['astar_max_s'] * 1e3:.2f}) | {n * 1e3:.2f} ({row['neural_min_s'] * 1e3:.2f}–"
                     f"{row['neural_max_s'] * 1e3:.2f}) | {s * 1e3:.2f} | {a / s:.2f} | {n / s:.2f} |")
    lines += ["", "## Travel time in three current modes (Figure 12)", "",
              "max|Vc|/Vg = 2.5 (strong), 1.5 (middle), 0.5 (weak). astar and neural agree to 1e-9 and with "
              "scipy's Dijkstra on every map and mode (the run stops if they do not).", "",
              "| map | strong | middle | weak |", "|---|---|---|---|"]
    for row in r["travel_time"]:
        lines.append(f"| {row['map']} | " + " | ".join(_h(row[mode]["astar_s"]) for mode in
                                                      ("strong", "middle", "weak")) + " |")
    lines += ["", "### Any heading: 8, 16 and 32 moves", "",
              "The same maps and modes with 16 and 32 moves (the piecewise edge model: each piece of a long move "
              "flown with the current of the cell it crosses), and how much sooner they arrive than the paper's "
              "8 moves. In strong currents only headings close to the current are feasible and the 45° grid often "
              "misses them. Again astar, neural and scipy's Dijkstra agree on every entry.", "",
              "| map | mode | 8 moves | 16 moves | 32 moves | 16 vs 8 | 32 vs 8 |", "|---|---|---|---|---|---|---|"]
    for row in r["travel_time"]:
        for mode in ("strong", "middle", "weak"):
            m = row[mode]["by_moves"]
            lines.append(f"| {row['map']} | {mode} | {_h(m['8'])} | {_h(m['16'])} | {_h(m['32'])} | "
                         f"{_gain(m['8'], m['16'])} | {_gain(m['8'], m['32'])} |")
    lines += ["", "## Traditional vs improved A* (Table 1, Figure 7)", "",
              "Strong-current 18×38 map, Vg = 0.4107 m/s; cells 0-based (the paper's (1,1) is our 0,0).", "",
              "| route | improved A* | traditional A* | traditional feasible | distance improved / traditional |",
              "|---|---|---|---|---|"]
    for row in r["table1"]:
        lines.append(f"| {tuple(row['start'])} → {tuple(row['goal'])} | {_h(row['improved_s'])} | "
                     f"{_h(row['traditional_s'])} | {'yes' if row['traditional_feasible'] else 'no'} | "
                     f"{row['improved_km']:.1f} / {row['traditional_km']:.1f} km |")
    w = r["waypoints"]
    p = w["paper"]
    lines += ["", "## Waypoints on the 71×158 map (Figure 13)", "",
              "Neural grid path, λ = 1000 m, h/f = 1/5.", "",
              "| | ours | paper |", "|---|---|---|",
              f"| inflection points (start and goal included) | {w['inflection_points']} | {p['inflection_points']} |",
              f"| waypoints | {w['waypoints']} | {p['waypoints']} |",
              f"| maximum dive depth | {w['max_dive_depth_m']:.4f} m | {p['max_dive_depth_m']} m |",
              f"| minimum dive depth | {w['min_dive_depth_m']:.4f} m | {p['min_dive_depth_m']} m |", "",
              "![planning time](planning_time.png)", "", "![travel time](travel_time.png)", "",
              "![Table 1 routes](table1_routes.png)", "", "![sawtooth](sawtooth_71x158.png)", ""]
    return "\n".join(lines)
