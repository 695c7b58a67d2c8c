"""The shelf and the coast: glidable water, starts and goals snapped onto it, the coastal gap of the currents
product filled, real bathymetry as it is shipped, and infeasibility said of the ocean."""

from __future__ import annotations

import json
import shutil
from dataclasses import replace
from pathlib import Path

import layouts
import netCDF4
import numpy as np
import oracle
import pytest
from conftest import invoke, make_grid, random_field, reported, run_cli, write_grid_nc
from seabed import depth_under, etopo5_seabed

from glidermission.ocean.build import build_grid
from glidermission.ocean.spec import EnvironmentSpec
from glidermission.plan import PlannerSpec, plan_path

MISSIONS = Path(__file__).parents[1] / "src" / "glidermission" / "missions"
DATA = MISSIONS / "data"
ETOPO5 = DATA / "etopo5_taiwan.cdf"
SHARED_ETOPO5 = Path(__file__).parents[2] / "shared" / "data" / "etopo5_taiwan.cdf"
NEED = 20.0  # default bottom clearance 10 m + minimum dive 10 m
EARTH_KM = 6371.0


def shallow_map(rng, ny=24, nx=36):
    """A strong-current map with scattered shallows (8-19 m) and a 14 m bank across it with one deep gap."""
    u, v, depth = random_field(rng, ny, nx, 0.8, 0.3)
    depth[rng.random((ny, nx)) < 0.08] = rng.uniform(8.0, 19.0)
    depth[:, nx // 2] = 14.0  # the bank
    depth[ny // 3, nx // 2 - 1:nx // 2 + 2] = 400.0  # its one deep gap, open on both sides
    depth[1:4, 1:4] = depth[ny - 4:ny - 1, nx - 4:nx - 1] = 500.0
    return u, v, depth


@pytest.mark.parametrize("algorithm", ["astar", "neural"])
@pytest.mark.parametrize("neighbours", [8, 32])
@pytest.mark.parametrize("seed", [0, 1])
def test_plan_time_is_the_dijkstra_optimum_over_glidable_cells(algorithm, neighbours, seed):
    u, v, depth = shallow_map(np.random.default_rng(seed))
    grid = make_grid(u, v, depth).glidable_for(NEED)
    u, v = grid.u, grid.v  # the currents as the map keeps them (float32)
    start, goal = (2, 2), (depth.shape[1] - 3, depth.shape[0] - 3)
    path = plan_path(grid, start, goal, 0.3, PlannerSpec(algorithm=algorithm, neighbours=neighbours))
    glidable_only = np.where(depth >= NEED, depth, -1.0)  # the oracle knows only water and land
    expected = oracle.solve_n(u, v, glidable_only, 0.3, 1000.0, start, goal, neighbours)
    assert np.isfinite(expected)
    assert path.graph_time_s == pytest.approx(expected, rel=1e-9)
    cells = np.asarray(path.cells)
    assert (depth[cells[:, 1], cells[:, 0]] >= NEED).all()
    assert (depth.shape[1] // 2, depth.shape[0] // 3) in {tuple(c) for c in cells.tolist()}  # through the gap
    # the shallow cells would have been faster: the planner kept out of water it could have used
    assert oracle.solve_n(u, v, depth, 0.3, 1000.0, start, goal, neighbours) < expected


def test_a_plan_through_shallows_flies_with_every_dive_clear_of_the_seabed(tmp_path):
    u, v, depth = shallow_map(np.random.default_rng(3))
    grid = write_grid_nc(tmp_path / "shallows.nc", u, v, depth)
    out = tmp_path / "o"
    result = run_cli("plan", "--grid", grid, "--start-cell", "2,2", "--goal-cell", f"{depth.shape[1] - 3},"
                     f"{depth.shape[0] - 3}", "--formats", "json", "--out", out)
    assert result.returncode == 0, result.stderr
    doc = json.loads((out / "plan.json").read_text())
    water = (depth > 0) & np.isfinite(u)
    assert doc["grid"]["too_shallow_cells"] == int((water & (depth < NEED)).sum())
    assert f"{doc['grid']['too_shallow_cells']} water cells too shallow" in result.stdout
    t = doc["trajectory"]
    assert (np.asarray(t["z_m"]) <= depth_under(depth, (0.0, 0.0, 1000.0), t["x_m"], t["y_m"]) - 10.0 + 1e-6).all()


def test_a_goal_ringed_by_shallow_water_is_infeasible_and_says_so(tmp_path):
    u, v, depth = np.zeros((15, 15)), np.zeros((15, 15)), np.full((15, 15), 800.0)
    depth[8:13, 8:13] = 12.0  # a 12 m ring ...
    depth[9:12, 9:12] = 300.0  # ... around a deep basin holding the goal
    grid = write_grid_nc(tmp_path / "ringed.nc", u, v, depth)
    for algorithm in ("astar", "neural", "astar-distance"):
        result = invoke("plan", "--grid", grid, "--start-cell", "1,1", "--goal-cell", "10,10", "--algorithm",
                        algorithm, "--out", tmp_path / algorithm)
        assert result.returncode == 1, (algorithm, result.stderr)
        lines = reported(result.stderr)
        assert len(lines) == 1 and "shallower than 20 m" in lines[0] and "rings the goal" in lines[0], lines
        assert not (tmp_path / algorithm).exists()
    # the same basin with 8 m of clearance and 4 m dives: 12 m is glidable, and the plan goes in
    result = invoke("plan", "--grid", grid, "--start-cell", "1,1", "--goal-cell", "10,10", "--bottom-clearance",
                    "8", "--min-dive-depth", "4", "--formats", "json", "--out", tmp_path / "shallow-vehicle")
    assert result.returncode == 0, result.stderr


def test_time_varying_plans_keep_out_of_the_shallows_too(tmp_path):
    u, v, depth = shallow_map(np.random.default_rng(4))
    ny, nx = depth.shape
    path = tmp_path / "series.nc"
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("time", 2)
        ds.createDimension("y", ny)
        ds.createDimension("x", nx)
        ds.createVariable("x", "f8", ("x",))[:] = np.arange(nx) * 1000.0
        ds.createVariable("y", "f8", ("y",))[:] = np.arange(ny) * 1000.0
        t = ds.createVariable("time", "f8", ("time",))
        t.units = "hours since 2016-01-26 00:00:00"
        t[:] = [0.0, 240.0]
        for name, data in (("u", u), ("v", v)):
            ds.createVariable(name, "f8", ("time", "y", "x"))[:] = np.stack([data, data])  # steady in time
        ds.createVariable("depth", "f8", ("y", "x"))[:] = depth
        ds.cell_size_m = 1000.0
    out = tmp_path / "o"
    result = run_cli("plan", "--grid", path, "--time-varying", "--start-cell", "2,2", "--goal-cell",
                     f"{nx - 3},{ny - 3}", "--neighbours", "8", "--formats", "json", "--out", out)
    assert result.returncode == 0, result.stderr
    doc = json.loads((out / "plan.json").read_text())
    assert doc["currents"]["time_varying"] is True
    expected = oracle.solve(u, v, np.where(depth >= NEED, depth, -1.0), 0.3, 1000.0, (2, 2), (nx - 3, ny - 3))
    assert doc["planner"]["graph_time_s"] == pytest.approx(expected, rel=1e-4)  # a series is kept packed at 0.2 mm/s


# ---- the move set, said honestly -------------------------------------------------------------------------------

def test_a_way_that_only_more_headings_find_is_named_as_such(tmp_path):
    # a uniform current of 2·Vg toward the east leaves ground directions within 30° of east: 8 moves have only
    # east, 32 moves have (3, 1) at 18.4°
    u, v, depth = np.full((8, 14), 0.6), np.zeros((8, 14)), np.full((8, 14), 500.0)
    grid = write_grid_nc(tmp_path / "jet.nc", u, v, depth)
    result = invoke("plan", "--grid", grid, "--start-cell", "0,1", "--goal-cell", "9,4", "--neighbours", "8",
                    "--refine", "off", "--out", tmp_path / "a")
    assert result.returncode == 1
    assert "--neighbours 32" in result.stderr and "with 32 moves a way exists" in result.stderr
    result = invoke("plan", "--grid", grid, "--start-cell", "0,1", "--goal-cell", "9,4", "--neighbours", "32",
                    "--formats", "json", "--out", tmp_path / "b")
    assert result.returncode == 0, result.stderr
    result = invoke("plan", "--grid", grid, "--start-cell", "0,1", "--goal-cell", "9,4", "--formats", "json", "--out",
                    tmp_path / "d")
    assert result.returncode == 0, result.stderr  # the default: 32 moves, refined
    # due north against nothing but a cross current of 2·Vg: no heading at all makes it
    result = invoke("plan", "--grid", grid, "--start-cell", "3,0", "--goal-cell", "3,7", "--out", tmp_path / "c")
    assert result.returncode == 1
    assert "on every way through, at any heading" in result.stderr and "--neighbours" not in result.stderr


# ---- real bathymetry as it is shipped ---------------------------------------------------------------------------

def test_the_bundled_etopo5_is_the_shared_file_byte_for_byte():
    if not SHARED_ETOPO5.is_file():
        pytest.skip("the shared data folder is not beside this checkout")
    assert ETOPO5.read_bytes() == SHARED_ETOPO5.read_bytes()


def _etopo5():
    with netCDF4.Dataset(ETOPO5) as ds:
        assert ds.data_model == "NETCDF3_CLASSIC" and "ROSE" in ds.variables
        rose = np.ma.filled(ds["ROSE"][:].astype(float), np.nan)
        return ds["ETOPO05_Y"][:].astype(float), ds["ETOPO05_X"][:].astype(float), rose


def test_etopo5_as_debian_ships_it_is_read_with_heights_turned_into_depths():
    lat, lon, rose = _etopo5()
    assert lon.min() > 100  # 0-360° longitudes
    env = EnvironmentSpec(currents=DATA / "oscar_currents_final_20160126.nc", bathymetry=ETOPO5,
                          bbox=(121.0, 24.5, 123.0, 26.0), cell_size_m=4000.0, bathymetry_var="ROSE",
                          bathymetry_positive="up")
    grid = build_grid(env)
    # each cell holds the shallowest sample inside it: find every sample's cell independently
    from pyproj import Proj

    proj = Proj(grid.crs)
    la2, lo2 = np.meshgrid(lat, lon, indexing="ij")
    px, py = proj(lo2, la2)
    cx = np.floor((px - grid.x[0]) / grid.cell_size_m + 0.5).astype(int)
    cy = np.floor((py - grid.y[0]) / grid.cell_size_m + 0.5).astype(int)
    inside = (cx >= 0) & (cx < grid.cols) & (cy >= 0) & (cy < grid.rows)
    expected = {}
    for x, y, h in zip(cx[inside], cy[inside], rose[inside]):
        expected[(x, y)] = min(expected.get((x, y), np.inf), -h)
    got = np.array([grid.depth[y, x] if np.isfinite(grid.depth[y, x]) else -np.inf for x, y in expected])
    want = np.array(list(expected.values()))
    land = want <= 0
    assert land.any() and (~land).sum() > 30
    np.testing.assert_allclose(got[~land], want[~land])
    assert (got[land] <= 0).all()
    # the same file with no options: its long name says relief, so heights
    same = build_grid(EnvironmentSpec(currents=env.currents, bathymetry=ETOPO5, bbox=env.bbox, cell_size_m=4000.0))
    np.testing.assert_array_equal(same.depth, grid.depth)
    # told the other way round, the deep sea becomes land and the land sea
    flipped = build_grid(replace(env, bathymetry_positive="down"))
    assert (flipped.depth[grid.depth > 100.0] < -100.0).all()
    assert (flipped.depth[grid.depth < 0.0] > 0.0).any()


def test_an_unnamed_bathymetry_variable_asks_for_the_options(tmp_path):
    silent = Path(shutil.copy(ETOPO5, tmp_path / "silent.cdf"))
    with netCDF4.Dataset(silent, "a") as ds:
        ds["ROSE"].delncattr("long_name")
    args = ["--currents", DATA / "oscar_currents_final_20160126.nc", "--bbox", "121,24.5,123,26", "--start",
            "25.3,122.5", "--goal", "25.8,122.5", "--formats", "json"]
    result = invoke("plan", "--bathymetry", silent, *args, "--out", tmp_path / "a")
    assert result.returncode == 2 and "--bathymetry-positive" in result.stderr, result.stderr
    result = invoke("plan", "--bathymetry", silent, "--bathymetry-var", "DEPTH", *args, "--out", tmp_path / "b")
    assert result.returncode == 2 and "no 2-D variable 'DEPTH'" in result.stderr and "ROSE" in result.stderr
    result = invoke("plan", "--bathymetry", silent, "--bathymetry-var", "ROSE", "--bathymetry-positive", "up", *args,
                    "--out", tmp_path / "c")
    assert result.returncode == 0, result.stderr
    result = invoke("plan", "--bathymetry", silent, "--bathymetry-positive", "sideways", *args, "--out", tmp_path / "d")
    assert result.returncode == 2 and "one of up, down" in result.stderr


def test_currents_named_by_the_user(tmp_path):
    def field(lat, lon):
        return np.full(lat.shape, 0.2), np.full(lat.shape, -0.1)

    source = layouts.oscar_v2(tmp_path / "plain.nc", field, lat=np.arange(20.0, 27.01, 0.25),
                              lon=np.arange(120.0, 126.01, 0.25))
    renamed = tmp_path / "renamed.nc"
    with netCDF4.Dataset(source) as src, netCDF4.Dataset(renamed, "w") as dst:
        for name, dim in src.dimensions.items():
            dst.createDimension(name, dim.size)
        for name, var in src.variables.items():
            new = {"u": "east_cur", "v": "north_cur"}.get(name, name)
            out = dst.createVariable(new, var.dtype, var.dimensions, fill_value=getattr(var, "_FillValue", None))
            out.setncatts({k: var.getncattr(k) for k in var.ncattrs() if k not in ("_FillValue", "standard_name")})
            out[:] = var[:]
    args = ["--currents", renamed, "--bathymetry", ETOPO5, "--bbox", "122.5,21,124.5,23", "--start", "21.5,123",
            "--goal", "22.5,124", "--formats", "json"]
    result = invoke("plan", *args, "--out", tmp_path / "a")
    assert result.returncode == 2 and "--currents-var" in result.stderr
    result = invoke("plan", *args, "--currents-var", "east_cur,north_cur", "--out", tmp_path / "b")
    assert result.returncode == 0, result.stderr
    grid = netCDF4.Dataset(tmp_path / "b" / "grid.nc")
    with grid:
        lat = grid["lat"][:]
        u, v = grid["u"][:], grid["v"][:]
    # 0.2 east, -0.1 north, rotated onto the grid's axes by at most a degree here
    speed = np.hypot(u, v)[np.isfinite(u)]
    np.testing.assert_allclose(speed, np.hypot(0.2, 0.1), rtol=1e-5)
    assert lat.shape == u.shape


# ---- the coastal gap ------------------------------------------------------------------------------------------

def _haversine_km(lat1, lon1, lat2, lon2):
    p1, p2 = np.radians(lat1), np.radians(lat2)
    a = np.sin((p2 - p1) / 2) ** 2 + np.cos(p1) * np.cos(p2) * np.sin(np.radians(lon2 - lon1) / 2) ** 2
    return 2 * EARTH_KM * np.arcsin(np.sqrt(a))


@pytest.fixture(scope="module")
def gap_files(tmp_path_factory):
    """An open-sea bathymetry (deep everywhere) and currents with a hole of missing values, 0.25° apart."""
    d = tmp_path_factory.mktemp("gap")
    lat = np.arange(20.0, 24.01, 0.25)
    lon = np.arange(120.0, 124.01, 0.25)

    def field(la, lo):
        hole = (np.abs(la - 22.0) < 0.8) & (np.abs(lo - 122.0) < 0.8)
        east = 0.1 + 0.05 * (la - 22.0) + 0.02 * (lo - 122.0) ** 2
        north = -0.05 + 0.03 * np.sin(lo)
        return np.where(hole, np.nan, east), np.where(hole, np.nan, north)

    currents = layouts.oscar_v2(d / "oscar.nc", field, lat=lat, lon=lon)
    bathymetry = layouts.gebco(d / "gebco.nc", lambda la, lo: np.full(la.shape, 3000.0), lat=(19.5, 24.5),
                               lon=(119.5, 124.5), arcsec=120.0)
    return currents, bathymetry, lat, lon, field


def test_the_gap_is_filled_from_the_nearest_product_value_up_to_the_fill_distance(gap_files):
    currents, bathymetry, lat, lon, field = gap_files
    spec = EnvironmentSpec(currents=currents, bathymetry=bathymetry, bbox=(120.5, 20.5, 123.5, 23.5),
                           cell_size_m=5000.0, fill_distance_m=40_000.0)
    grid = build_grid(spec)
    none = build_grid(replace(spec, fill_currents="none"))
    zero = build_grid(replace(spec, fill_currents="zero"))
    la2, lo2 = np.meshgrid(lat, lon, indexing="ij")
    with netCDF4.Dataset(currents) as ds:  # as stored (float32, fill values), stored (time, lon, lat)
        east, north = (np.ma.filled(ds[name][0].astype(float), np.nan).T for name in ("u", "v"))
    valid = np.isfinite(east)
    # the product's samples after filling, computed here by brute force on the sphere
    filled_e, filled_n = east.copy(), north.copy()
    for i, j in zip(*np.nonzero(~valid)):
        dist = _haversine_km(la2[i, j], lo2[i, j], la2[valid], lo2[valid])
        if dist.min() <= 40.0:
            k = int(np.argmin(dist))
            filled_e[i, j], filled_n[i, j] = east[valid][k], north[valid][k]
    still_missing = ~np.isfinite(filled_e)
    assert still_missing.any() and (np.isfinite(filled_e) & ~valid).any()
    # bilinear from the definition: the corners with a value, re-weighted among themselves
    fy = np.interp(grid.lat, lat, np.arange(lat.size))
    fx = np.interp(grid.lon, lon, np.arange(lon.size))
    i0 = np.minimum(np.floor(fy).astype(int), lat.size - 2)
    j0 = np.minimum(np.floor(fx).astype(int), lon.size - 2)
    ty, tx = fy - i0, fx - j0

    def bilinear(values):
        total, weight = np.zeros(grid.shape), np.zeros(grid.shape)
        for di, dj, w in ((0, 0, (1 - ty) * (1 - tx)), (0, 1, (1 - ty) * tx), (1, 0, ty * (1 - tx)), (1, 1, ty * tx)):
            corner = values[i0 + di, j0 + dj]
            ok = np.isfinite(corner)
            total += np.where(ok, corner * w, 0.0)
            weight += np.where(ok, w, 0.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(weight > 1e-12, total / weight, np.nan)

    share = bilinear(np.where(valid, 1.0, np.where(np.isfinite(filled_e), 0.0, np.nan)))
    np.testing.assert_array_equal(grid.water, np.isfinite(share))
    np.testing.assert_array_equal(grid.filled & grid.water, np.isfinite(share) & (share < 1 - 1e-9))
    assert grid.filled_cells == int((share < 1 - 1e-9).sum()) > 0
    # the filled currents are the nearest product values (speed: the grid's axes are rotated from east/north)
    speed = np.hypot(bilinear(filled_e), bilinear(filled_n))
    speeds = np.hypot(grid.u, grid.v, dtype=np.float64)[grid.water]
    np.testing.assert_allclose(speeds, speed[grid.water], rtol=2**-23, atol=1e-12)  # the map keeps float32
    # none: today's behaviour, the gap is not water
    np.testing.assert_array_equal(none.water, np.isfinite(bilinear(np.where(valid, 1.0, np.nan))))
    assert none.filled_cells == 0
    # zero: the same cells, and where every corner was filled the current is exactly 0
    np.testing.assert_array_equal(zero.water, grid.water)
    inner = grid.water & (share == 0.0)
    assert inner.any() and (zero.u[inner] == 0).all() and (zero.v[inner] == 0).all()


def test_none_refuses_a_start_in_the_gap_and_says_how_to_fill(gap_files, tmp_path):
    currents, bathymetry, *_ = gap_files
    args = ["--currents", currents, "--bathymetry", bathymetry, "--bbox", "120.5,20.5,123.5,23.5", "--cell-size",
            "5000", "--start", "22.0,122.6", "--goal", "21.0,121.0", "--formats", "json"]
    result = invoke("plan", *args, "--fill-currents", "none", "--out", tmp_path / "none")
    assert result.returncode == 2, result.stderr
    assert "water without currents" in result.stderr and "--fill-currents" in result.stderr
    result = invoke("plan", *args, "--out", tmp_path / "nearest")
    assert result.returncode == 0, result.stderr
    doc = json.loads((tmp_path / "nearest" / "plan.json").read_text())
    assert doc["currents"]["fill"] == "nearest" and doc["currents"]["filled_cells"] > 0
    with netCDF4.Dataset(tmp_path / "nearest" / "grid.nc") as ds:
        filled = ds["filled"][:] > 0
    x, y = doc["route"]["start_cell"]
    assert filled[y, x]


# ---- starts and goals onto glidable water -------------------------------------------------------------------------

def test_a_start_in_shallow_water_moves_to_the_nearest_glidable_cell_within_the_snap_distance(tmp_path):
    # the shelf north of Taiwan, over the real ETOPO5: a start in 2 km water too shallow for the default vehicle
    base = ["--currents", DATA / "oscar_currents_final_20160126.nc", "--bathymetry", ETOPO5, "--bbox",
            "119.3,24.8,121.5,26.3", "--goal", "25.5,120.8", "--formats", "json"]
    grid = build_grid(EnvironmentSpec(currents=DATA / "oscar_currents_final_20160126.nc", bathymetry=ETOPO5,
                                      bbox=(119.3, 24.8, 121.5, 26.3))).glidable_for(NEED)
    shallow = np.argwhere(grid.water & ~grid.glidable)
    dist_to_glidable = []
    ys, xs = np.nonzero(grid.glidable)
    for y, x in shallow:
        dist_to_glidable.append(np.hypot(grid.x[xs] - grid.x[x], grid.y[ys] - grid.y[y]).min())
    dist_to_glidable = np.array(dist_to_glidable)
    near = shallow[np.argmin(np.abs(dist_to_glidable - 3000.0))]
    far = shallow[np.argmin(np.abs(dist_to_glidable - 8000.0))]
    assert dist_to_glidable.max() > 6000.0
    lat, lon = grid.lat[near[0], near[1]], grid.lon[near[0], near[1]]
    result = invoke("plan", *base, "--start", f"{lat},{lon}", "--out", tmp_path / "a")
    assert result.returncode == 0, result.stderr
    doc = json.loads((tmp_path / "a" / "plan.json").read_text())
    snap = doc["route"]["start_snap"]
    assert snap["moved_from"].endswith("m of water") and 0 < snap["distance_m"] <= 5000.0
    x, y = doc["route"]["start_cell"]
    assert grid.depth[y, x] >= NEED
    assert f"start moved {snap['distance_m'] / 1000:.1f} km" in result.stdout
    lat, lon = grid.lat[far[0], far[1]], grid.lon[far[0], far[1]]
    result = invoke("plan", *base, "--start", f"{lat},{lon}", "--out", tmp_path / "b")
    assert result.returncode == 2
    assert "--snap-distance" in result.stderr and "nearest water at least 20 m deep" in result.stderr
    result = invoke("plan", *base, "--start", f"{lat},{lon}", "--snap-distance", "60000", "--out", tmp_path / "c")
    assert result.returncode == 0, result.stderr


# ---- the shelf mission over real bathymetry -------------------------------------------------------------------------

def test_the_shelf_mission_starts_in_the_coastal_gap_and_flies_clear_of_the_seabed(tmp_path):
    out = tmp_path / "shelf"
    result = run_cli("plan", MISSIONS / "shelf.toml", "--formats", "json", "--out", out)
    assert result.returncode == 0, result.stderr
    doc = json.loads((out / "plan.json").read_text())
    assert doc["currents"]["filled_cells"] > 1000 and doc["currents"]["fill"] == "nearest"
    with netCDF4.Dataset(out / "grid.nc") as ds:
        filled = ds["filled"][:] > 0
    depth, frame = etopo5_seabed(ETOPO5, out / "grid.nc")
    sx, sy = doc["route"]["start_cell"]
    assert filled[sy, sx] and doc["route"]["start_snap"]["moved_from"] is None  # planned from the coastal gap
    gap = run_cli("plan", MISSIONS / "shelf.toml", "--fill-currents", "none", "--snap-distance", "1000", "--formats",
                  "json", "--out", tmp_path / "none")
    assert gap.returncode == 2 and "in water without currents (the product's coastal gap" in gap.stderr
    # 20-30 km off the real coast: the nearest ETOPO5 land sample, measured on the sphere
    lat, lon, rose = _etopo5()
    la2, lo2 = np.meshgrid(lat, lon, indexing="ij")
    start = doc["waypoints"][0]
    off = _haversine_km(start["lat"], start["lon"], la2[rose >= 0], lo2[rose >= 0]).min()
    assert 20.0 <= off <= 30.0, off
    # it runs on the shelf (under 200 m) and ends beyond the shelf break
    cells = np.asarray(doc["path_cells"])
    under = depth[cells[:, 1], cells[:, 0]]
    assert (under >= NEED).all()
    assert (under < 200.0).mean() > 0.3 and under[-1] > 500.0
    # every point of the flown sawtooth clears the seabed under it (10 m of clearance)
    t = doc["trajectory"]
    assert (np.asarray(t["z_m"]) <= depth_under(depth, frame, t["x_m"], t["y_m"]) - 10.0 + 1e-6).all()
    assert "currents filled (nearest) into the product's coastal gap" in result.stdout


def test_the_recordings_mark_the_shallows_and_the_filled_currents(tmp_path):
    from rerun.chunk import RrdReader

    out = tmp_path / "shelf"
    result = run_cli("plan", MISSIONS / "shelf.toml", "--formats", "json,rrd", "--out", out)
    assert result.returncode == 0, result.stderr
    doc = json.loads((out / "plan.json").read_text())
    images = []
    for chunk in RrdReader(str(out / "plan.rrd")).stream().filter(content="/map/coast"):
        batch = chunk.to_record_batch()
        if "Image:buffer" in batch.schema.names:
            fmt = batch.column("Image:format").to_pylist()[0][0]
            buffer = np.asarray(batch.column("Image:buffer").to_pylist()[0][0], dtype=np.uint8)
            images.append(buffer.reshape(fmt["height"], fmt["width"], 4))
    (image,) = images
    assert image.shape[:2] == (doc["grid"]["rows"], doc["grid"]["cols"])
    with netCDF4.Dataset(out / "grid.nc") as ds:
        filled = ds["filled"][:] > 0
        depth = np.ma.filled(ds["depth"][:], np.nan)
    shallow = (depth > 0) & (depth < doc["grid"]["min_glidable_depth_m"])
    alpha = image[::-1, :, 3]  # the image's first row is the north
    np.testing.assert_array_equal(alpha == 210, shallow)
    np.testing.assert_array_equal(alpha == 90, filled & ~shallow & (depth > 0))
    assert shallow.sum() == doc["grid"]["too_shallow_cells"] > 0


def test_ensemble_members_and_surface_re_plans_keep_out_of_the_shallows_too(tmp_path):
    from datetime import datetime

    from glidermission.sim.replanner import Forecast, replan_from
    from glidermission.travel import GlideSettings
    from glidermission.usecases.ensemble import EnsembleSpec, members
    from glidermission.usecases.spec import MissionSpec

    u, v, depth = shallow_map(np.random.default_rng(5))
    path = write_grid_nc(tmp_path / "shallows.nc", u, v, depth)
    glide = GlideSettings(bottom_clearance_m=12.0, min_dive_depth_m=10.0)
    spec = MissionSpec(vehicle=glide, environment=EnvironmentSpec(grid=path))
    found = members(spec, EnsembleSpec(perturb=2, current_noise_mps=0.01, seed=1))
    shallow = int(((depth > 0) & (depth < 22.0)).sum())
    assert [m.grid.too_shallow_cells for m in found] == [shallow, shallow]
    # a re-plan from a surfacing fix, in a forecast read without any vehicle settings
    forecast = Forecast("f", datetime(2016, 1, 26), make_grid(u, v, depth))
    goal = (depth.shape[1] - 3, depth.shape[0] - 3)
    replan = replan_from(forecast, datetime(2016, 1, 26), 0.0, (2000.0, 2000.0), (goal,), PlannerSpec(), glide)
    assert replan.mission is not None, replan
    w = replan.mission.waypoints
    cx, cy = np.rint(w.x_m / 1000.0).astype(int), np.rint(w.y_m / 1000.0).astype(int)
    assert (depth[cy, cx] >= 22.0).all()  # every surfacing lies over water the re-planned route may use
    expected = oracle.solve(u, v, np.where(depth >= 22.0, depth, -1.0), 0.3, 1000.0, (2, 2), goal)
    assert replan.mission.travel_time_s == pytest.approx(expected, rel=0.02)  # the glide cycles of that route
