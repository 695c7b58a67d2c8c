"""`glidermission experiment paper`: the files it writes and numbers checked independently."""

from __future__ import annotations

import json
import math

import numpy as np
import oracle
import pytest
from conftest import kept, run_cli

from glidermission.ocean import read_grid
from glidermission.usecases.spec import load_mission


@pytest.fixture(scope="module")
def experiment(tmp_path_factory):
    out = tmp_path_factory.mktemp("exp") / "paper"
    result = run_cli("experiment", "paper", "--out", out, "--repeats", "1", timeout=600)
    assert result.returncode == 0, result.stderr
    assert "Planning time" in result.stdout
    return out, json.loads((out / "results.json").read_text())


def test_writes_the_report_results_and_figures(experiment):
    out, results = experiment
    for name in ("report.md", "results.json", "planning_time.png", "travel_time.png", "table1_routes.png",
                 "sawtooth_71x158.png"):
        assert (out / name).stat().st_size > 0
    for png in out.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(results["planning_time"]) == 10 and results["machine"]["numpy"]
    report = (out / "report.md").read_text()
    assert "| 71x158 |" in report and results["machine"]["platform"] in report


def test_travel_times_match_an_independent_dijkstra(experiment):
    import glidermission

    _, results = experiment
    folder = __import__("pathlib").Path(glidermission.__file__).parent / "missions" / "paper"
    modes = {"strong": 2.5, "middle": 1.5, "weak": 0.5}
    for row in results["travel_time"][::3]:
        s = load_mission(folder / f"{row['map']}.toml")
        g = read_grid(s.environment.grid)
        speed = s.vehicle.speed_mps
        u, v = g.u.astype(np.float64), g.v.astype(np.float64)
        peak = np.hypot(u, v)[g.water].max()
        for mode, ratio in modes.items():
            k = ratio * speed / peak
            best = oracle.solve(kept(u * k), kept(v * k), g.depth, speed, g.cell_size_m, s.route.start.cell,
                                s.route.goal.cell)
            got = row[mode]["astar_s"]
            assert (got is None and not np.isfinite(best)) or got == pytest.approx(best, rel=1e-9)
            assert row[mode]["neural_s"] == got


def test_table1_compares_three_routes(experiment):
    _, results = experiment
    rows = results["table1"]
    assert [r["start"] for r in rows] == [[0, 0], [25, 7], [0, 16]]
    for r in rows:
        assert r["improved_s"] > 0
        if r["traditional_feasible"]:
            assert r["improved_s"] <= r["traditional_s"]
        assert r["traditional_km"] <= r["improved_km"] + 1e-9


def test_waypoint_counts_follow_from_the_path(experiment):
    """Recount turns, cycles and dive depths from the neural path with the paper's rule (h/f = 1/5, λ = 1000 m
    in deep water), written here with plain numpy."""
    import glidermission
    from glidermission.ocean.build import load_environment
    from glidermission.plan import PlannerSpec, plan_path

    _, results = experiment
    w = results["waypoints"]
    s = load_mission(__import__("pathlib").Path(glidermission.__file__).parent / "missions" / "paper" /
                     "71x158.toml")
    grid = load_environment(s.environment, s.vehicle.speed_mps, s.vehicle.min_water_m)
    assert grid.depth[grid.water].min() > 1010.0  # deep everywhere: ε = λ on every leg
    cells = plan_path(grid, s.route.start.cell, s.route.goal.cell, s.vehicle.speed_mps, PlannerSpec("neural")).cells
    steps = np.diff(cells, axis=0)
    turns = [0] + [i + 1 for i in range(len(steps) - 1) if tuple(steps[i]) != tuple(steps[i + 1])] + [len(cells) - 1]
    lengths = [grid.cell_size_m * math.hypot(*(cells[b] - cells[a])) for a, b in zip(turns[:-1], turns[1:])]
    cycles = [math.ceil(length / 5000.0 - 1e-9) for length in lengths]
    dives = [0.2 * length / n for length, n in zip(lengths, cycles)]
    assert w["inflection_points"] == len(turns)
    assert w["waypoints"] == sum(cycles) + 1
    # each cycle's dive is solved by shooting (to 1e-6 of its length): h = γ × the distance between surfacings
    assert w["max_dive_depth_m"] == pytest.approx(max(dives), rel=1e-5)
    assert w["min_dive_depth_m"] == pytest.approx(min(dives), rel=1e-5)
    assert math.isfinite(w["travel_time_s"])


def test_table1_tie_breaks_match_an_enumeration_of_every_shortest_route(experiment):
    """Walk every shortest-distance route of the Table 1 map one by one (depth-first, written here), and time each
    with the oracle's edges: count, feasible count and time range must be those the report gives."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    import glidermission

    _, results = experiment
    s = load_mission(__import__("pathlib").Path(glidermission.__file__).parent / "missions" / "paper" / "18x38.toml")
    g = read_grid(s.environment.grid)
    u, v = g.u.astype(np.float64), g.v.astype(np.float64)
    peak = np.hypot(u, v)[g.water].max()
    k = 2.5 * s.vehicle.speed_mps / peak
    u, v, depth = kept(u * k), kept(v * k), g.depth
    ny, nx = depth.shape
    zero = np.zeros_like(u)
    src, dst, w = oracle.edges(zero, zero, depth, 1.0, g.cell_size_m, cost="distance")
    graph = csr_matrix((w, (src, dst)), shape=(ny * nx, ny * nx))
    out = {}
    for a, b, length in zip(src.tolist(), dst.tolist(), w.tolist(), strict=True):
        out.setdefault(a, []).append((b, length))
    for row in results["table1"]:
        start = row["start"][1] * nx + row["start"][0]
        goal = row["goal"][1] * nx + row["goal"][0]
        to_goal = dijkstra(graph.T.tocsr(), directed=True, indices=goal)
        best = to_goal[start]
        routes, stack = [], [(start, [start], 0.0)]
        while stack:
            node, cells, walked = stack.pop()
            if node == goal:
                routes.append([(c % nx, c // nx) for c in cells])
                continue
            for nxt, length in out.get(node, []):
                if abs(walked + length + to_goal[nxt] - best) <= 1e-6:
                    stack.append((nxt, cells + [nxt], walked + length))
        times = [oracle.path_cost(u, v, depth, s.vehicle.speed_mps, g.cell_size_m, r) for r in routes]
        feasible = [t for t in times if math.isfinite(t)]
        ties = row["ties"]
        assert ties["routes"] == len(routes) and ties["feasible"] == len(feasible)
        if feasible:
            assert ties["min_s"] == pytest.approx(min(feasible), rel=1e-9)
            assert ties["max_s"] == pytest.approx(max(feasible), rel=1e-9)
            assert row["traditional_s"] in [pytest.approx(t, rel=1e-9) for t in feasible]  # one of them
        else:
            assert ties["min_s"] is None and not row["traditional_feasible"]


def test_the_paper_schedule_times_and_counts_its_iterations(experiment):
    out, results = experiment
    for row in results["planning_time"]:
        assert row["neural_paper_iterations"] > row["neural_sweeps"] >= 1
        assert row["neural_paper_median_s"] > 0
    bank = results["bank"]
    assert bank["waypoints_with_bank"] > bank["waypoints_without_bank"]
    assert bank["min_dive_depth_m"] <= bank["bank_depth_m"] - bank["bottom_clearance_m"] + 1e-6
    assert bank["least_water_under_the_sawtooth_m"] >= bank["bottom_clearance_m"] - 1e-6
    report = (out / "report.md").read_text()
    assert "## Where this departs from the paper" in report and "0.828–0.882" in report
    assert "neural (paper) ms" in report and "| 8 |" in report


def test_results_json_reads_back_to_what_it_says_and_the_report_is_made_from_it(experiment):
    from glidermission.experiment.report import markdown
    from glidermission.experiment.results_json import read_results, results_document

    out, results = experiment
    back = read_results(out / "results.json")
    assert json.loads(json.dumps(results_document(back))) == results
    assert markdown(back) == (out / "report.md").read_text()
    assert back.table1[0].ties.routes == results["table1"][0]["ties"]["routes"]
