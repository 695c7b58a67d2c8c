"""What a new user meets: bad outputs, implausible files, typing slips, and the exit status of each outcome."""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from pathlib import Path

import netCDF4
import numpy as np
import pytest
from conftest import invoke, one_line, random_field, write_grid_nc

from glidermission.resources import bundled

DATA = bundled("data")
OSCAR = DATA / "oscar_currents_final_20160126.nc"
ETOPO5 = DATA / "etopo5_taiwan.cdf"
PRODUCT = ["--bathymetry", ETOPO5, "--bbox", "122,21,124,24", "--start", "21.5,122.8", "--goal", "23.5,123.3",
           "--cell-size", "4000"]


@pytest.fixture(scope="module")
def grid(tmp_path_factory):
    rng = np.random.default_rng(3)
    u, v, depth = random_field(rng, 20, 30, 0.5, 0.4)
    return write_grid_nc(tmp_path_factory.mktemp("grid") / "grid.nc", u, v, depth)


def litter(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if p.name.endswith(".part") or ".glidermission-" in p.name)


def route(grid: Path) -> list:
    return ["--grid", grid, "--start-cell", "1,1", "--goal-cell", "28,18", "--speed", "0.4"]


def test_an_output_that_cannot_be_a_folder_is_refused_before_planning(tmp_path, grid):
    afile = tmp_path / "afile"
    afile.write_text("mine\n")
    readonly = tmp_path / "readonly"
    readonly.mkdir()
    readonly.chmod(0o555)
    try:
        for out, said in ((afile, "is a file, not a folder"), ("/dev/null", "is a file, not a folder"),
                          (readonly, "is read-only")):
            assert said in one_line(invoke("plan", *route(grid), "--out", out))
        assert list(readonly.iterdir()) == [] and afile.read_text() == "mine\n"
    finally:
        readonly.chmod(0o755)
    folder = tmp_path / "folder"
    folder.mkdir()
    assert "is a folder; give a file name" in one_line(invoke("grid", "--currents", OSCAR, *PRODUCT[:4],
                                                              "--out", folder))
    assert list(folder.iterdir()) == [] and litter(tmp_path) == []
    assert "the folder you are in" in one_line(invoke("plan", *route(grid), "--out", ".", cwd=tmp_path))


def _product(tmp: Path, name: str, change) -> Path:
    """A copy of the bundled OSCAR file with its eastward velocity changed, its attributes kept."""
    path = tmp / name
    shutil.copy(OSCAR, path)
    with netCDF4.Dataset(path, "a") as ds:
        var = ds["u"]
        var.set_auto_mask(False)
        values = var[:]
        var[:] = change(values)
    return path


def test_implausible_values_are_refused_with_where_they_are(tmp_path):
    def fill(values):
        values = values.copy()
        values[0, 20, 12] = 1e30  # an undeclared fill value, at 123°E 22°N
        return values

    cms = _product(tmp_path, "cms.nc", lambda values: np.where(values == -999.0, values, values * 100))
    filled = _product(tmp_path, "filled.nc", fill)
    said = one_line(invoke("plan", "--currents", cms, *PRODUCT, "--out", tmp_path / "o1"))
    assert "m/s at latitude" in said and "look like cm/s" in said and "'m s-1'" in said
    said = one_line(invoke("plan", "--currents", filled, *PRODUCT, "--out", tmp_path / "o2"))
    assert "1e+30 m/s at latitude" in said and "undeclared fill value" in said
    u = np.zeros((20, 30))
    u[5, 7] = 1e30
    fill_grid = write_grid_nc(tmp_path / "fill.nc", u, np.zeros_like(u), np.full(u.shape, 500.0))
    assert "1e+30 m/s at cell 7,5" in one_line(invoke("plan", *route(fill_grid), "--out", tmp_path / "o3"))
    depth = np.full((20, 30), 500.0)
    depth[3, 4] = 99999.0
    deep = write_grid_nc(tmp_path / "deep.nc", np.zeros_like(depth), np.zeros_like(depth), depth)
    assert "depth of 99999 m at cell 4,3" in one_line(invoke("plan", *route(deep), "--out", tmp_path / "o4"))
    assert not any((tmp_path / f"o{k}").exists() for k in range(1, 5))


def test_size_guards_come_before_any_allocation(tmp_path, grid):
    huge = tmp_path / "huge.nc"
    with netCDF4.Dataset(huge, "w") as ds:  # declares 10^10 cells and holds none
        ds.createDimension("y", 100_000)
        ds.createDimension("x", 100_000)
        for name in "xy":
            ds.createVariable(name, "f8", (name,))
        for name in ("u", "v", "depth"):
            ds.createVariable(name, "f4", ("y", "x"))
        ds.cell_size_m = 1000.0
    said = one_line(invoke("plan", *route(huge), "--out", tmp_path / "o"))
    assert "10,000,000,000 cells: planning it needs about 1.4 TB at its peak" in said  # 140 bytes a cell
    assert "this machine has free" in said and "coarser --cell-size" in said
    said = one_line(invoke("plan", "--currents", OSCAR, *PRODUCT[:4], "--cell-size", "10", "--start", "21.5,122.8",
                           "--goal", "23.5,123.3", "--out", tmp_path / "o"))
    assert "needs about" in said and "more than the" in said
    assert "--glide-ratio 10000 is not plausible" in one_line(invoke("plan", *route(grid), "--glide-ratio", "1e4",
                                                                     "--out", tmp_path / "o"))
    assert "--speed 1e+308 is not plausible" in one_line(invoke("plan", *route(grid), "--speed", "1e308",
                                                                "--out", tmp_path / "o"))
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(("args", "said"), [
    (["--start", "122.8,21.5", "--goal", "24.1,123.3"], "the order is LAT,LON: did you mean 21.5,122.8?"),
    (["--bbox", "124.8,21,121,25.6"], "spans 356.2° of longitude eastward from 124.8 to 121"),
    (["--bbox", "121,25.6,124.8,21"], "did you mean 121,21,124.8,25.6?"),
])
def test_slips_in_positions_get_a_hint(tmp_path, args, said):
    assert said in one_line(invoke("plan", *args, "--out", tmp_path / "o"))


def test_a_start_outside_a_grid_file_says_what_the_grid_covers(tmp_path):
    out = tmp_path / "planned"
    assert invoke("plan", "--out", out, "--formats", "json").returncode == 0
    said = one_line(invoke("plan", "--grid", out / "grid.nc", "--start", "10,122", "--goal", "24.1,123.3",
                           "--out", tmp_path / "o"))
    assert "outside the grid, which spans latitude 20.99" in said and "widen" not in said


def test_an_infeasible_mission_exits_1_and_says_so(tmp_path):
    strong = np.zeros((1, 5))
    jet = write_grid_nc(tmp_path / "jet.nc", strong, strong + 0.9, np.ones((1, 5)) * 100)
    said = one_line(invoke("plan", "--grid", jet, "--start-cell", "0,0", "--goal-cell", "4,0", "--out",
                           tmp_path / "o"), status=1)
    assert "currents are stronger than the vehicle" in said and not (tmp_path / "o").exists()
    out = tmp_path / "distance"
    ran = invoke("plan", "--algorithm", "astar-distance", "--speed", "0.15", "--out", out)
    assert ran.returncode == 1 and "NOT FEASIBLE" in ran.stdout, ran.stdout
    doc = json.loads((out / "plan.json").read_text())
    assert doc["feasible"] is False and not (out / "mission.waypoints").exists()
    assert set(os.listdir(out)) == {"plan.json", "grid.nc"}


def test_a_replay_refuses_a_plan_folder_planned_again(tmp_path, grid):
    out = tmp_path / "plan"
    assert invoke("plan", *route(grid), "--formats", "json", "--out", out).returncode == 0
    assert invoke("simulate", out).returncode == 0
    kept = tmp_path / "sim.json"
    shutil.copy(out / "sim.json", kept)
    replayed = invoke("simulate", "--replay", kept, "--out", tmp_path / "again")
    assert replayed.returncode == 0, replayed.stderr
    assert invoke("plan", "--grid", grid, "--start-cell", "1,1", "--goal-cell", "5,15", "--speed", "0.4",
                  "--formats", "json", "--out", out).returncode == 0
    assert not (out / "sim.json").exists()  # the new plan's folder holds no run of the old one
    said = one_line(invoke("simulate", "--replay", kept, "--out", tmp_path / "stale"))
    assert "was flown on another plan" in said and not (tmp_path / "stale").exists()


def test_a_simulated_run_that_does_not_arrive_exits_1(tmp_path):
    calm = np.zeros((20, 30))
    depth = np.full(calm.shape, 800.0)
    still = write_grid_nc(tmp_path / "still.nc", calm, calm, depth)
    against = write_grid_nc(tmp_path / "against.nc", calm - 0.9, calm, depth)  # faster than the vehicle, westward
    out = tmp_path / "plan"
    assert invoke("plan", "--grid", still, "--start-cell", "1,10", "--goal-cell", "28,10", "--speed", "0.4",
                  "--formats", "json", "--out", out).returncode == 0
    ran = invoke("simulate", out, "--grid", against)
    assert ran.escaped is None and ran.returncode == 1, (ran.stdout, ran.stderr)
    assert "did not arrive" in ran.stdout and (out / "sim.json").exists()  # the record of the failure is kept


def test_degenerate_missions_are_refused_not_planned_empty(tmp_path, grid):
    one = write_grid_nc(tmp_path / "one.nc", np.zeros((1, 1)), np.zeros((1, 1)), np.full((1, 1), 500.0))
    tiny = write_grid_nc(tmp_path / "mm.nc", np.zeros((20, 30)), np.zeros((20, 30)), np.full((20, 30), 500.0),
                         cell=0.001)  # 1 mm cells: the whole route is 3 cm
    for args, said in ((["--grid", grid, "--start-cell", "4,4", "--goal-cell", "4,4"], "the same cell"),
                       (["--grid", one, "--start-cell", "0,0", "--goal-cell", "0,0"], "the same cell"),
                       (["--grid", tiny, "--start-cell", "1,1", "--goal-cell", "28,18"],
                        "shorter than one glide cycle of the 10 m minimum dive depth")):
        assert said in one_line(invoke("plan", *args, "--out", tmp_path / "o"))
        assert not (tmp_path / "o").exists()


def test_the_readme_builds_the_grid_once_in_the_folder_it_is_in(tmp_path):
    """The README's "build the grid once" lines, word for word, in a fresh folder holding the bundled missions: a
    single output file may go into the folder you are in (only plan folders may not)."""
    import shlex

    text = (Path(__file__).parents[1] / "README.md").read_text()
    block = text.split("# build the grid once", 1)[1].split("\n", 1)[1].split("```", 1)[0].replace("\\\n", " ")
    shutil.copytree(bundled("data"), tmp_path / "missions" / "data")
    commands = [shlex.split(line) for line in block.splitlines() if line.strip()]
    assert [c[:2] for c in commands] == [["glidermission", "grid"], ["glidermission", "plan"]]
    for command in commands:
        ran = invoke(*command[1:], cwd=tmp_path)
        assert ran.returncode == 0, ran.stderr
    assert (tmp_path / "grid.nc").is_file() and json.loads((tmp_path / "again" / "plan.json").read_text())["feasible"]


def test_the_size_guard_follows_memory_not_a_fixed_count(tmp_path):
    """Past the 16 M cells once refused whatever the machine: a 4100 x 4100 grid is planned where 8 GB may be taken,
    refused in one line, with the estimate, under a budget of 1 GB; the demo under 10 MB. A series costs scratch disk,
    not memory: refused only when the temporary directory has no room for it."""
    from glidermission.errors import OptionError
    from glidermission.ocean.gridmap import check_size

    check_size(4100, 4100, budget=8 * 10**9)
    with pytest.raises(OptionError, match=r"16,810,000 cells: planning it needs about 2\.4 GB .* 1\.0 GB --max-m"):
        check_size(4100, 4100, budget=10**9)
    # ten days hourly on 2000 x 2000 is 3.8 GB of packed currents, kept on disk: 1 GB of memory is enough
    check_size(2000, 2000, 240, budget=10**9)
    free = shutil.disk_usage(tempfile.gettempdir()).free
    snapshots = 4 * free // (4 * 2000 * 2000)  # four times what the scratch disk holds: other tests free some
    with pytest.raises(OptionError, match=rf"{snapshots} snapshots of 4,000,000 cells need .* of scratch space in "
                                          rf"{re.escape(tempfile.gettempdir())}.*TMPDIR.*time window"):
        check_size(2000, 2000, snapshots, budget=10**15)
    with pytest.raises(OptionError, match=r"2,147,488,281 cells, more than the 2,147,483,647 a plan can index"):
        check_size(46341, 46341, budget=10**15)  # a cell's predecessor is an int32, whatever memory there is
    said = one_line(invoke("plan", "--max-memory", "10M", "--out", tmp_path / "o"))
    assert "396 x 511 = 202,356 cells: planning it needs about 28.3 MB" in said and "10.0 MB --max-memory" in said
    assert not (tmp_path / "o").exists()
    assert "not an amount of memory" in one_line(invoke("plan", "--max-memory", "lots", "--out", tmp_path / "o"))
