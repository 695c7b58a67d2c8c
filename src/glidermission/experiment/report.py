"""report.md: the experiment's tables, what they say about the paper's claims, and where our setup departs."""

from __future__ import annotations

import statistics

from .results import MODES, PAPER_WAYPOINTS, ExperimentResults, PlanningTime, Spread


def _h(seconds: float | None) -> str:
    return "—" if seconds is None else f"{seconds / 3600:.2f} h"


def _s(seconds: float | None) -> str:
    return "infeasible" if seconds is None else f"{seconds:,.0f} s"


def _gain(base: float | None, other: float | None) -> str:
    if other is None:
        return "—"
    if base is None:
        return "feasible only here"
    return f"{100 * (other - base) / base:+.1f} %"


def _span(values: list) -> str:
    """The range of one column over the maps, as "low–high"."""
    return f"{min(values)}–{max(values)}"


def _ms(spread: Spread) -> str:
    return f"{spread.median_s * 1e3:.2f} ({spread.min_s * 1e3:.2f}–{spread.max_s * 1e3:.2f})"


def _sweeps(rows: tuple[PlanningTime, ...]) -> str:
    return _span([row.neural_sweeps for row in rows])


def _iterations(rows: tuple[PlanningTime, ...]) -> str:
    return _span([row.neural_paper_iterations for row in rows])


def _flips(r: ExperimentResults) -> list:
    """The Table 1 routes whose traditional A* is feasible here and not in the paper, or the other way round."""
    return [row for row in r.table1 if (row.traditional_s is None) != (row.paper_traditional_s is None)]


def _figure11(r: ExperimentResults) -> list[str]:
    rows = r.planning_time
    lines = ["## Planning time (Figure 11)", "",
             f"Grid in memory to path, median of {r.repeats} runs (min–max), kernels loaded beforehand, and "
             "scipy's Dijkstra on the same graph (graph build + solve). The neural grid runs on both schedules "
             "(`--neural-schedule`): `paper`, the paper's synchronous update (every neuron from the previous "
             "iteration's activities), and `sweep`, our default (Gauss-Seidel sweeps over a dirty list). Both reach "
             "the same optimum.", "",
             "| map | cells | astar ms | neural (paper) ms | iterations | neural (sweep) ms | sweeps | "
             "scipy Dijkstra ms |", "|---|---|---|---|---|---|---|---|"]
    for row in rows:
        lines.append(f"| {row.map} | {row.cells} | {_ms(row.astar)} | {_ms(row.neural_paper)} | "
                     f"{row.neural_paper_iterations} | {_ms(row.neural)} | {row.neural_sweeps} | "
                     f"{row.scipy.median_s * 1e3:.2f} |")
    ordered = sorted(rows, key=lambda x: x.cells)
    by_size = [row.map for row in ordered]
    faster = [row.map for row in ordered if row.astar.median_s < row.neural_paper.median_s]
    slower = [name for name in by_size if name not in faster]
    if not faster or not slower:
        found = (f"{'A*' if faster else 'the neural grid'} is faster on all {len(rows)} maps, so there is no "
                 "crossover.")
    elif set(faster) == set(by_size[:len(faster)]):
        found = (f"A* is faster on the {len(faster)} smallest maps ({', '.join(faster)}) and the neural grid on "
                 f"the {len(slower)} largest ({', '.join(slower)}): the crossover holds.")
    elif set(faster) == set(by_size[-len(faster):]):
        found = (f"the crossover is there but the other way round: the neural grid is faster on the {len(slower)} "
                 f"smallest maps ({', '.join(slower)}) and A* on the {len(faster)} largest ({', '.join(faster)}).")
    else:
        found = (f"A* is faster on {', '.join(faster)} and the neural grid on {', '.join(slower)}: no clean "
                 "crossover by size.")
    lines += ["", "**The paper's claim** (its Figure 11, without a pre-opened parallel pool): A* is faster on small "
              "maps and the neural grid on large ones. Tested as the paper states it, with the synchronous update: "
              + found + f" The synchronous update needs {_iterations(rows)} iterations "
              "here — about as many as the longest chain of moves to the goal, so its cost grows as (cells × side "
              f"length) — against {_sweeps(rows)} sweeps for "
              "our schedule, which is why the sweep schedule is the faster one on every map. With a pre-opened "
              "pool the paper has the neural grid always faster; Matlab's pool has no counterpart here (our "
              "kernels are compiled and loaded before timing, the nearest analogue), so that claim is not tested."]
    return lines


def _figure12(r: ExperimentResults) -> list[str]:
    rows = r.travel_time
    lines = ["", "## Travel time in three current modes (Figure 12)", "",
             "max|Vc|/Vg = 2.5 (strong), 1.5 (middle), 0.5 (weak), the paper's 8 moves. astar and neural agree to "
             "1e-9 and with scipy's Dijkstra on every map and mode (the run stops if they do not).", "",
             "| map | strong | middle | weak | fastest mode |", "|---|---|---|---|---|"]
    not_strong = []
    for row in rows:
        times = {mode: row.mode(mode).astar_s for mode in MODES}
        known = {m: t for m, t in times.items() if t is not None}
        fastest = min(known, key=known.get) if known else "—"
        if fastest != "strong":
            not_strong.append(row)
        lines.append(f"| {row.map} | " + " | ".join(_h(times[m]) for m in MODES) + f" | {fastest} |")
    if not_strong:
        worst = max(not_strong, key=lambda row: (row.strong.astar_s or float("inf")) /
                    min(t for t in (row.mode(m).astar_s for m in MODES) if t is not None))
        lines += ["", f"**The paper's claim**: travel time is shortest in the strong mode on every map. Here the "
                  f"strong mode is not the fastest on {len(not_strong)} of {len(rows)} maps "
                  f"({', '.join(row.map for row in not_strong)}); on {worst.map} strong takes "
                  f"{_h(worst.strong.astar_s)} against {_h(worst.weak.astar_s)} weak."]
    else:
        lines += ["", "**The paper's claim**: travel time is shortest in the strong mode on every map — it holds on "
                  "every map here."]
    lines += ["",
              "Scaling one field up helps only where the current runs with the route; our fields are synthetic "
              "(jets and eddies at random, `scripts/make_paper_maps.py`), not the paper's OSCAR fields, and on some "
              "maps the strong field runs across or against the start-to-goal line, so scaling it up slows the "
              "route. It is a property of these fields, not of the method; the paper's claim cannot be tested "
              "without its fields."]
    lines += ["", "### Any heading: 8, 16 and 32 moves", "",
              "The same maps and modes with 16 and 32 moves (the piecewise edge model: each piece of a long move "
              "flown with the current of the cell it crosses), and how much sooner they arrive than the paper's "
              "8 moves. Again astar, neural and scipy's Dijkstra agree on every entry.", "",
              "| map | mode | 8 moves | 16 moves | 32 moves | 16 vs 8 | 32 vs 8 |", "|---|---|---|---|---|---|---|"]
    gains16, gains32, opened = [], [], 0
    for row in rows:
        for mode in MODES:
            m = row.mode(mode).by_moves
            lines.append(f"| {row.map} | {mode} | {_h(m[8])} | {_h(m[16])} | {_h(m[32])} | "
                         f"{_gain(m[8], m[16])} | {_gain(m[8], m[32])} |")
            if m[8] is not None:
                gains16 += [100 * (m[16] - m[8]) / m[8]] if m[16] is not None else []
                gains32 += [100 * (m[32] - m[8]) / m[8]] if m[32] is not None else []
            elif m[32] is not None:
                opened += 1
    if gains16 and gains32:
        lines += ["", f"What more headings change: the median route is {-statistics.median(gains16):.1f} % sooner "
                  f"with 16 moves and {-statistics.median(gains32):.1f} % with 32 (at best "
                  f"{-min(gains32):.1f} %); " + (f"{opened} map-and-mode cases that 8 moves cannot cross at all "
                                                 "open with 32; " if opened else "")
                  + "in strong currents only headings close to the current can be flown, and the 45° grid often "
                  "has none of them."]
    return lines


def _table1(r: ExperimentResults) -> list[str]:
    lines = ["", "## Traditional vs improved A* (Table 1, Figure 7)", "",
             "Strong-current 18×38 map, Vg = 0.4107 m/s; cells 0-based (the paper's (1,1) is our 0,0). **The map is "
             "our choice**: the paper does not say which map Table 1 uses. 18×38 is the smallest of its ten maps "
             "that holds the three routes (they reach column 25 and row 16), with the paper's speed for it.", "",
             "| route | improved A* | traditional A* | paper: improved | paper: traditional | shortest routes "
             "(feasible) | improved / traditional over the tie-breaks |", "|---|---|---|---|---|---|---|"]
    for row in r.table1:
        ties = row.ties
        spread = "—" if ties.min_s is None else f"{row.improved_s / ties.max_s:.3f}–{row.improved_s / ties.min_s:.3f}"
        lines.append(f"| {tuple(row.start)} → {tuple(row.goal)} | {_s(row.improved_s)} | "
                     f"{_s(row.traditional_s)} | {_s(row.paper_improved_s)} | "
                     f"{_s(row.paper_traditional_s)} | {ties.routes} ({ties.feasible}) | {spread} |")
    lines += ["", "The improved A* is never slower than the traditional one, as in the paper. "
              + "".join(f"Route {tuple(row.start)} → {tuple(row.goal)} flips: the paper's traditional A* "
                        f"arrives ({_s(row.paper_traditional_s)} against {_s(row.paper_improved_s)}); "
                        + ("ours is blocked by the current" if row.traditional_s is None else "ours arrives")
                        + f" ({row.ties.feasible} of the {row.ties.routes} shortest routes can be "
                        "flown). " for row in _flips(r))
              + "A distance-only planner returns one of many routes of equal length; which one is its "
              "tie-breaking, and their travel times differ, so the last column gives the range of the ratio over "
              "every shortest-distance route the currents let through — the share of a Table 1 comparison that "
              "is the tie-break rather than the method."]
    return lines


def _figure13(r: ExperimentResults) -> list[str]:
    w, p, b, sea = r.waypoints, PAPER_WAYPOINTS, r.bank, r.seabed
    return ["", "## Waypoints on the 71×158 map (Figure 13)", "",
            "Neural grid path, λ = 1000 m, h/f = 1/5, the paper's rule (h/f over the ground).", "",
            "| | ours | paper |", "|---|---|---|",
            f"| inflection points (start and goal included) | {w.inflection_points} | {p.inflection_points} |",
            f"| waypoints | {w.waypoints} | {p.waypoints} |",
            f"| maximum dive depth | {w.max_dive_depth_m:.4f} m | {p.max_dive_depth_m} m |",
            f"| minimum dive depth | {w.min_dive_depth_m:.4f} m | {p.min_dive_depth_m} m |", "",
            f"Our {w.inflection_points} inflection points and {w.waypoints} waypoints against the paper's "
            f"{p.inflection_points} and {p.waypoints} come from a different map: the same size, start, goal and "
            "speed, but our synthetic field, so another route with other turns. The rule itself is checked "
            "independently in the tests (turns, cycles per leg and dive depths recounted from the path). The water "
            f"on the paper's maps here is {sea.min_m:.0f}–{sea.max_m:.0f} m deep, deeper than λ, so the seabed "
            "never cuts a dive in this experiment.", "",
            f"**With a shallow bank.** The same route over the same map with a round bank laid across its middle "
            f"(a {b.bank_depth_m:.0f} m plateau of radius {b.bank_radius_cells} cells, flanks falling "
            f"{b.bank_flank_m:.0f} m per cell): {b.waypoints_with_bank} waypoints instead of "
            f"{b.waypoints_without_bank}; "
            f"{b.cycles_shallower_than_bank_top} cycles dive no deeper than the plateau, the shallowest to "
            f"{b.min_dive_depth_m:.1f} m (the plateau less the {b.bottom_clearance_m:.0f} m clearance); the "
            f"least water under the flown sawtooth, recomputed from the cells, is "
            f"{b.least_water_under_the_sawtooth_m:.1f} m. Deep water keeps its {b.max_dive_depth_m:.0f} m "
            "dives: only the cycles over the bank are shallow (the bottom panel of the figure)."]


def _demo(r: ExperimentResults) -> list[str]:
    d = r.demo_time_varying
    lines = ["", "## Currents that change in time: the demo", "",
             f"The bundled demo (`missions/demo.toml`) planned on its first OSCAR day alone, as the paper plans on "
             f"one snapshot, and through both days (`{d.files}`, linear in between, held after the last) with "
             "the time-dependent A*: on the paper's 8 moves, on 32, and on 32 refined to any heading (what `plan` "
             "does by default). The times are the routes' (the refined line's where refined).", "",
             "| moves | one snapshot | both days | change | FIFO |", "|---|---|---|---|---|"]
    for row in d.rows:
        fifo = "—" if row.fifo_holds is None else ("holds" if row.fifo_holds else "fails")
        moves = f"{row.neighbours}, refined" if row.refined else f"{row.neighbours}"
        lines.append(f"| {moves} | {_h(row.static_s)} | {_h(row.time_varying_s)} | "
                     f"{_gain(row.static_s, row.time_varying_s)} | {fifo} |")
    lines += ["", "What it changes: the frozen snapshot is not the sea the glider meets over a week; planning "
              "through the forecast's days finds the route the later currents favour. Where FIFO fails (a move "
              "that opens by waiting), the time-dependent A* gives the earliest arrival that never waits, and "
              "`plan` says so."]
    return lines


def _continuous(r: ExperimentResults) -> list[str]:
    def over(t: float | None, best: float) -> str:
        return "infeasible" if t is None else f"{100 * (t / best - 1):+.2f} %"

    lines = ["", "## Beyond the paper: the continuous optimum", "",
             "A glider holds any heading. Mission time of the glide cycles (flown open loop) over the continuous "
             "optimum, 1 km cells, Vg = 0.3 m/s: the paper's 8 moves, 16 and 32, 32 refined to any heading (the "
             "default of `plan`) and the level-set planner.", "",
             "| field | reference | 8 moves | 16 moves | 32 moves | 32 refined (default) | level set |",
             "|---|---|---|---|---|---|---|"]
    for row in r.continuous:
        lines.append(f"| {row.field} | {row.reference} | " + " | ".join(
            over(t, row.reference_s) for t in (row.moves8_s, row.moves16_s, row.moves32_s, row.refined_s,
                                               row.levelset_s)) + " |")
    return lines


def _departures(r: ExperimentResults) -> list[str]:
    timing = r.planning_time
    return ["", "## Where this departs from the paper", "",
            "- **The fields.** Our ten maps have the paper's sizes, start and goal cells and speeds on synthetic "
            "strong-current fields; the paper's are cut from OSCAR. Absolute travel times, routes, turns and "
            "waypoint counts differ for that reason alone.",
            "- **Figure 11, the neural grid's schedule.** Our default (`sweep`) is not the paper's model: it "
            f"converges in {_sweeps(timing)} "
            "sweeps where the paper's synchronous update takes "
            f"{_iterations(timing)} "
            "iterations (about the side length in general: some 400 on a 400×400 map). The timing comparison "
            "with A* is therefore made with `--neural-schedule paper`; the default's speed is ours, not the "
            "paper's.",
            "- **Figure 12.** Where the strong mode is not the fastest (above), that is our fields; the paper's "
            "claim is about its fields.",
            "- **Table 1.** The 18×38 map is our choice (the paper does not say); route "
            + ", ".join(f"{tuple(x.start)} → {tuple(x.goal)}" for x in _flips(r))
            + " flips between feasible and infeasible for the traditional A*; the traditional A*'s numbers depend "
            "on its tie-breaking among equal-length routes, reported above as a range.",
            "- **Figure 13.** Different map, different turns; the seabed never bites on these deep maps, so the "
            "bank variant shows the seabed logic.",
            "- **Beyond the paper.** 16 and 32 moves and currents that change in time are not in the paper; they "
            "are reported as extra columns and the demo's time-varying run, each with what it changes.",
            "- **The glide.** The paper's rule (h/f over the ground) is used here for comparison; glidermission's "
            "default keeps h/f through the water at a fixed pitch, as a glider flies (README, \"The glide\")."]


def markdown(r: ExperimentResults) -> str:
    """The report as Markdown: each claim of the paper, what was measured and what it says."""
    m = r.machine
    lines = ["# The paper's experiments on glidermission's maps", "",
             f"glidermission {m.glidermission}, Python {m.python}, numpy {m.numpy}, scipy {m.scipy}, "
             f"numba {m.numba} on {m.platform} ({m.cpus} CPUs). Regenerate with "
             "`glidermission experiment paper --out DIR`.", "",
             "The maps are the paper's sizes, start and goal cells and vehicle speeds (section 4.3.1) on synthetic "
             "strong-current fields (`missions/paper/`), not the paper's OSCAR fields, so absolute travel times "
             "differ from its figures; each section says what the numbers mean for the paper's claim, and the last "
             "section lists every departure from the paper.", ""]
    lines += _figure11(r) + _figure12(r) + _table1(r) + _figure13(r) + _demo(r) + _departures(r) + _continuous(r)
    lines += ["", "![planning time](planning_time.png)", "", "![travel time](travel_time.png)", "",
              "![Table 1 routes](table1_routes.png)", "", "![sawtooth](sawtooth_71x158.png)", ""]
    return "\n".join(lines)
