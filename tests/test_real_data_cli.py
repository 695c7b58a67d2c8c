"""Real-data input through the CLI: the bundled demo, mission files, and every bad input."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import layouts
import netCDF4
import numpy as np
import pytest
from conftest import invoke, reported, run_cli
from seabed import depth_under, etopo5_seabed

import glidermission

MISSIONS = Path(glidermission.__file__).parent / "missions"
DEMO_CURRENTS = MISSIONS / "data" / "oscar_currents_final_20160126.nc"
DEMO_BATHY = MISSIONS / "data" / "etopo5_taiwan.cdf"


def test_demo_data_is_small():
    total = sum(p.stat().st_size for p in (MISSIONS / "data").iterdir())
    assert total < 5 * 1024 * 1024


def test_plan_with_no_argument_plans_the_demo_in_glidable_water_all_the_way(tmp_path):
    result = run_cli("plan", "--formats", "json", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    doc = json.loads((tmp_path / "out" / "plan.json").read_text())
    assert doc["feasible"] and doc["travel_time_s"] > 86400
    # over the real seabed of the ETOPO5 file itself, read with netCDF4: every path cell is glidable water ...
    seabed, frame = etopo5_seabed(DEMO_BATHY, tmp_path / "out" / "grid.nc")
    cells = np.asarray(doc["path_cells"])
    assert (seabed[cells[:, 1], cells[:, 0]] >= 20.0).all()
    assert doc["grid"]["too_shallow_cells"] > 0  # the coast has shallows, and the route keeps out of them
    # ... and every point of the flown V's keeps 10 m of water under it
    t = doc["trajectory"]
    assert (np.asarray(t["z_m"]) <= depth_under(seabed, frame, t["x_m"], t["y_m"]) - 10.0 + 1e-6).all()


def test_paper_mission_runs(tmp_path):
    result = run_cli("plan", MISSIONS / "paper" / "32x70.toml", "--out", tmp_path / "o", "--formats", "json")
    assert result.returncode == 0, result.stderr
    doc = json.loads((tmp_path / "o" / "plan.json").read_text())
    assert doc["path_cells"][0] == [1, 30] and doc["path_cells"][-1] == [65, 10]
    assert doc["vehicle"]["speed_mps"] == 0.2865


def test_command_line_overrides_the_mission_file(tmp_path):
    mission = tmp_path / "m.toml"
    shutil.copy(MISSIONS / "paper" / "32x70.toml", mission)
    shutil.copy(MISSIONS / "paper" / "32x70.nc", tmp_path / "32x70.nc")
    result = run_cli("plan", mission, "--speed", "0.5", "--algorithm", "neural", "--out", tmp_path / "o",
                     "--formats", "json")
    assert result.returncode == 0, result.stderr
    doc = json.loads((tmp_path / "o" / "plan.json").read_text())
    assert doc["algorithm"] == "neural" and doc["vehicle"]["speed_mps"] == 0.5


def _bad_files(tmp: Path) -> dict[str, Path]:
    knots = tmp / "knots.nc"
    shutil.copy(DEMO_CURRENTS, knots)
    with netCDF4.Dataset(knots, "a") as ds:
        ds["u"].units = "knots"
    empty = layouts.oscar_v2(tmp / "nan.nc", lambda la, lo: (np.nan * la, np.nan * la),
                             lat=np.arange(20, 27.01, 0.25), lon=np.arange(120, 126.01, 0.25))
    corrupt = tmp / "corrupt.nc"
    corrupt.write_bytes(DEMO_CURRENTS.read_bytes()[:5000])
    return {"knots": knots, "nan": empty, "corrupt": corrupt}


def _mission(tmp: Path, body: str, name: str = "bad.toml") -> Path:
    path = tmp / name
    path.write_text(body)
    return path


def test_bad_real_data_input_is_one_line_exit_2_nothing_written(tmp_path):
    f = _bad_files(tmp_path)
    env = ["--bbox", "122,21,124,24", "--start", "21.5,122.8", "--goal", "23.9,123.3"]
    cases = {
        "velocity missing": (["--currents", DEMO_BATHY, "--bathymetry", DEMO_BATHY, *env], "velocity"),
        "unknown units": (["--currents", f["knots"], "--bathymetry", DEMO_BATHY, *env], "knots"),
        "box outside": (["--currents", DEMO_CURRENTS, "--bathymetry", DEMO_BATHY, "--bbox", "10,10,11,11",
                         "--start", "10.5,10.5", "--goal", "10.6,10.6"], "outside"),
        "all land": (["--currents", DEMO_CURRENTS, "--bathymetry", DEMO_BATHY, "--bbox", "120.7,23.3,121.0,23.8",
                      "--start", "23.5,120.8", "--goal", "23.6,120.9"], "land"),
        "currents all nan": (["--currents", f["nan"], "--bathymetry", DEMO_BATHY, *env], "missing"),
        "corrupt file": (["--currents", f["corrupt"], "--bathymetry", DEMO_BATHY, *env], "cannot read"),
        "time outside": (["--currents", DEMO_CURRENTS, "--bathymetry", DEMO_BATHY, *env, "--time", "2019-05-01"],
                         "outside"),
        "start on land": (["--currents", DEMO_CURRENTS, "--bathymetry", DEMO_BATHY, "--bbox", "120.5,22,122.5,24",
                           "--start", "23.5,120.9", "--goal", "23.0,122.2"], "land"),
        "depth on a surface product": (["--currents", DEMO_CURRENTS, "--bathymetry", DEMO_BATHY, *env,
                                        "--current-depth", "100"], "no depth levels"),
        "bad bbox": (["--currents", DEMO_CURRENTS, "--bathymetry", DEMO_BATHY, "--bbox", "122,24,124"], "box"),
        "wrong type in mission": ([_mission(tmp_path, '[vehicle]\nspeed_mps = "fast"\n')], "bad.toml:2"),
        "unknown key in mission": ([_mission(tmp_path, '[vehicle]\nspeed_mps = 0.3\n\n[route]\nstrat = 1\n',
                                             "typo.toml")], "typo.toml:5: route.strat: unknown key 'strat'"),
    }
    for name, (args, needle) in cases.items():
        out = tmp_path / f"out-{name.replace(' ', '-')}"
        result = invoke("plan", *args, "--out", out)
        lines = reported(result.stderr)
        assert result.escaped is None, (name, result.escaped)
        assert result.returncode == 2, (name, result.stderr)
        assert len(lines) == 1 and needle in lines[0], (name, result.stderr)
        assert not out.exists(), name


@pytest.mark.parametrize("bad", ["speed_mps = -1", "max_depth_m = \"deep\""])
def test_mission_schema_names_the_key(tmp_path, bad):
    path = _mission(tmp_path, f"[vehicle]\n{bad}\n")
    result = invoke("plan", path, "--out", tmp_path / "o")
    assert result.returncode == 2 and f"vehicle.{bad.split()[0]}" in result.stderr
