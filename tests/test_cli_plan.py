"""`glidermission plan --grid` through the real CLI: outputs, schema, and every error case."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import oracle
import pytest
from conftest import invoke, kept, random_field, reported, run_cli, write_grid_nc
from jsonschema import Draft202012Validator

SCHEMAS = Path(__file__).parents[1] / "schemas"


@pytest.fixture(scope="module")
def grid_file(tmp_path_factory):
    rng = np.random.default_rng(2)
    u, v, depth = random_field(rng, 20, 30, 1.5, 0.4, 0.05)
    depth[2, 2] = depth[17, 27] = 500.0
    depth[10, 10] = -20.0
    path = write_grid_nc(tmp_path_factory.mktemp("grid") / "grid.nc", u, v, depth)
    return path, (u, v, depth)


@pytest.mark.parametrize("algorithm", ["astar", "neural", "astar-distance"])
def test_plan_writes_plan_json_valid_against_schema(tmp_path, grid_file, algorithm):
    path, (u, v, depth) = grid_file
    out = tmp_path / "out"
    result = run_cli("plan", "--grid", path, "--start-cell", "2,2", "--goal-cell", "27,17", "--speed", "0.4",
                     "--algorithm", algorithm, "--neighbours", "8", "--out", out, "--formats", "json")
    assert result.returncode == 0, result.stderr
    assert "travel time" in result.stdout or "NOT FEASIBLE" in result.stdout
    doc = json.loads((out / "plan.json").read_text())
    Draft202012Validator(json.loads((SCHEMAS / "plan.schema.json").read_text())).validate(doc)
    assert doc["algorithm"] == algorithm
    assert doc["path_cells"][0] == [2, 2] and doc["path_cells"][-1] == [27, 17]
    assert doc["grid"] == {**doc["grid"], "rows": 20, "cols": 30, "cell_size_m": 1000.0}
    if algorithm != "astar-distance":
        assert doc["planner"]["graph_time_s"] == pytest.approx(oracle.solve(u, v, depth, 0.4, 1000.0, (2, 2), (27, 17)),
                                                     rel=1e-9)
    if algorithm == "neural":
        assert doc["planner"]["iterations"] >= 1


def test_current_ratio_word_rescales_the_field(tmp_path, grid_file):
    path, (u, v, depth) = grid_file
    out = tmp_path / "out"
    result = run_cli("plan", "--grid", path, "--start-cell", "2,2", "--goal-cell", "27,17", "--speed", "0.4",
                     "--current-ratio", "weak", "--neighbours", "8", "--out", out, "--formats", "json")
    assert result.returncode == 0, result.stderr
    k = 0.5 * 0.4 / np.hypot(u, v)[depth > 0].max()
    expected = oracle.solve(kept(u * k), kept(v * k), depth, 0.4, 1000.0, (2, 2), (27, 17))  # kept as float32 again
    assert json.loads((out / "plan.json").read_text())["planner"]["graph_time_s"] == pytest.approx(expected, rel=1e-9)


def _error_cases(tmp: Path, grid: Path):
    text = tmp / "notes.txt"
    text.write_text("this is not NetCDF\n")
    no_u = write_grid_nc(tmp / "no_u.nc", np.zeros((3, 3)), np.zeros((3, 3)), np.ones((3, 3)), drop=("u",))
    walled = np.ones((3, 5)) * 100
    walled[:, 2] = -1
    wall = write_grid_nc(tmp / "wall.nc", np.zeros((3, 5)), np.zeros((3, 5)), walled)
    base = ["--start-cell", "2,2", "--goal-cell", "27,17", "--speed", "0.4"]
    return {
        "start outside": (["--grid", grid, "--start-cell", "40,2", "--goal-cell", "27,17"], "outside the grid"),
        "goal on land": (["--grid", grid, "--start-cell", "2,2", "--goal-cell", "10,10"], "on land"),
        "unreachable by land": (["--grid", wall, "--start-cell", "0,0", "--goal-cell", "4,0"], "land"),
        "missing file": (["--grid", tmp / "nope.nc", *base], "no such file"),
        "not netcdf": (["--grid", text, *base], "not a readable NetCDF"),
        "missing u": (["--grid", no_u, "--start-cell", "0,0", "--goal-cell", "2,2"], "'u' is missing"),
        "zero speed": (["--grid", grid, "--start-cell", "2,2", "--goal-cell", "27,17", "--speed", "0"], "--speed"),
        "negative speed": (["--grid", grid, "--start-cell", "2,2", "--goal-cell", "27,17", "--speed", "-1"],
                           "--speed"),
        "malformed cell": (["--grid", grid, "--start-cell", "2;2", "--goal-cell", "27,17"], "not a cell"),
        "unknown algorithm": (["--grid", grid, *base, "--algorithm", "dijkstra"], "unknown algorithm"),
        "bad current ratio": (["--grid", grid, *base, "--current-ratio", "huge"], "current-ratio"),
        "currents without bathymetry": (["--currents", grid, "--bbox", "120,20,121,21", *base], "--bathymetry"),
    }


def test_every_error_is_one_line_exit_2_and_writes_nothing(tmp_path, grid_file):
    grid, _ = grid_file
    for name, (args, needle) in _error_cases(tmp_path, grid).items():
        out = tmp_path / f"out-{name.replace(' ', '-')}"
        result = invoke("plan", *args, "--out", out)
        assert result.escaped is None, (name, result.escaped)
        assert result.returncode == 2, (name, result.stdout, result.stderr)
        lines = reported(result.stderr)
        assert len(lines) == 1, (name, result.stderr)
        assert needle in lines[0], (name, lines[0])
        assert not out.exists() or not any(out.iterdir()), name


def test_an_error_through_the_real_process_has_no_traceback(tmp_path, grid_file):
    grid, _ = grid_file
    result = run_cli("plan", "--grid", grid, "--start-cell", "40,2", "--goal-cell", "27,17", "--out", tmp_path / "o")
    assert result.returncode == 2 and result.stderr.startswith("error: ") and "Traceback" not in result.stderr
    assert len(reported(result.stderr)) == 1 and not (tmp_path / "o").exists()


HEAVY = ("rerun", "mcap", "pymavlink", "matplotlib", "xarray", "numba", "scipy")
PROBE = """
import sys
from glidermission.cli import main
sys.argv = ["glidermission", "--help"]
try:
    main()
except SystemExit:
    pass
print("LOADED", sorted(name for name in {heavy!r} if name in sys.modules))
"""


def test_help_is_quick_to_import():
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-c", PROBE.format(heavy=HEAVY)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert "plan" in done.stdout and "simulate" in done.stdout
    assert done.stdout.strip().splitlines()[-1] == "LOADED []"


@pytest.mark.parametrize("command", ["plan", "upload", "vehicle", "simulate"])
def test_help_shows_forms_defaults_and_examples(command):
    ran = invoke(command, "--help")
    assert ran.returncode == 0 and "<bool>" not in ran.stdout and "Examples:" in ran.stdout
    if command == "plan":
        for said in ("--speed M/S", "(default 0.3)", "--algorithm astar|neural|astar-distance",
                     "slocum, seaglider, kml", "--start LAT,LON", "--bbox W,S,E,N"):
            assert said in ran.stdout, said
    if command == "upload":
        assert "  --start  " in ran.stdout and "--monitor" in ran.stdout and "tcp:HOST:PORT" in ran.stdout


def test_the_plan_summary_names_the_snapped_ends_and_the_arrival_in_utc(tmp_path):
    ran = invoke("plan", "--formats", "json", "--out", tmp_path / "o")
    doc = json.loads((tmp_path / "o" / "plan.json").read_text())
    first, last = doc["waypoints"][0], doc["waypoints"][-1]
    assert f"start {first['lat']:.5f}°N {first['lon']:.5f}°E" in ran.stdout
    assert f"goal {last['lat']:.5f}°N {last['lon']:.5f}°E" in ran.stdout
    arrival = last["eta_utc"][:16].replace("T", " ")
    assert f"arrives {arrival} UTC" in ran.stdout
    cycles = len(doc["waypoints"]) - 1
    assert f"{cycles} glide cycles on" in ran.stdout and f"{2 * cycles + 2} MAVLink mission items" in ran.stdout
