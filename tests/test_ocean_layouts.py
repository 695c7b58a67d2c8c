"""Every product layout of the reference, written as real files, read back onto the grid; NEMO and ROMS on their
curvilinear grids too."""

from __future__ import annotations

import json

import layouts
import netCDF4
import numpy as np
import pyproj
import pytest
from conftest import invoke, one_line, run_cli

from glidermission.errors import GlidermissionError
from glidermission.ocean.build import build_grid
from glidermission.ocean.geo import aeqd_crs
from glidermission.ocean.spec import EnvironmentSpec
from glidermission.plan import PlannerSpec, plan_path

BBOX = (122.0, 22.2, 124.0, 23.8)
ISLAND = (23.3, 122.6, 0.15)


def sources(currents, bathymetry, bbox, **options) -> EnvironmentSpec:
    return EnvironmentSpec(currents=currents, bathymetry=bathymetry, bbox=bbox, **options)


def east_north(lat, lon):
    """A field linear in lat/lon, which bilinear interpolation reproduces exactly at any resolution."""
    return 0.3 + 0.1 * (lat - 23) + 0.05 * (lon - 123), -0.1 + 0.08 * (lon - 123) - 0.03 * (lat - 23)


def depth_field(lat, lon):
    island = np.hypot(lat - ISLAND[0], (lon - ISLAND[1]) * np.cos(np.radians(23))) < ISLAND[2]
    return np.where(island, -40.0, 3000.0 + 200.0 * (lat - 23))


def expected_grid_current(grid):
    """Analytic currents at the cell centres, turned into grid axes by PROJ's meridian convergence."""
    east, north = east_north(grid.lat, grid.lon)
    gamma = np.radians(pyproj.Proj(grid.crs).get_factors(grid.lon, grid.lat).meridian_convergence)
    return east * np.cos(gamma) - north * np.sin(gamma), east * np.sin(gamma) + north * np.cos(gamma)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("layouts")
    return {
        "oscar_v1": layouts.oscar_v1(d / "oscar_vel2016.nc", east_north),
        "oscar_v2": layouts.oscar_v2(d / "oscar_currents_final_20160126.nc", east_north),
        "copernicus": layouts.copernicus(d / "cmems_mod_glo_phy.nc", east_north, lambda z: np.ones_like(z)),
        "hycom": layouts.hycom(d / "hycom_glby.nc", east_north),
        "gebco": layouts.gebco(d / "gebco_2024_n28.0_s18.0_w118.0_e128.0.nc", depth_field),
        "etopo2022": layouts.etopo2022(d / "ETOPO_2022_v1_60s_N90W180_surface.nc", depth_field),
        "etopo1": layouts.etopo1(d / "ETOPO1_Bed_g_gmt4.grd", depth_field),
        "nemo": layouts.nemo(d / "nemo_grid_T.nc", east_north),
        "roms": layouts.roms(d / "roms_his.nc", east_north),
    }


TOLERANCE = {"oscar_v1": 1e-6, "oscar_v2": 1e-6, "copernicus": 7e-4, "hycom": 1.2e-3, "nemo": 1e-6, "roms": 1e-6}


@pytest.mark.parametrize("product", ["oscar_v1", "oscar_v2", "copernicus", "hycom", "nemo", "roms"])
def test_currents_layouts_come_back_on_the_grid(files, product):
    grid = build_grid(sources(files[product], files["gebco"], BBOX, cell_size_m=2000.0))
    gx, gy = expected_grid_current(grid)
    water = grid.water
    assert water.mean() > 0.9
    assert np.nanmax(np.abs(grid.u[water] - gx[water])) < TOLERANCE[product]
    assert np.nanmax(np.abs(grid.v[water] - gy[water])) < TOLERANCE[product]


def test_every_currents_layout_plans_the_same_path(files):
    paths = {}
    for product in TOLERANCE:
        grid = build_grid(sources(files[product], files["gebco"], BBOX, cell_size_m=2000.0))
        paths[product] = plan_path(grid, (3, 3), (grid.cols - 4, grid.rows - 4), 0.35, PlannerSpec("astar"))
    reference = paths["oscar_v2"]
    for product, path in paths.items():
        assert path.travel_time_s == pytest.approx(reference.travel_time_s, rel=2e-3), product
    assert np.array_equal(paths["oscar_v1"].cells, reference.cells)


@pytest.mark.parametrize("product", ["gebco", "etopo2022", "etopo1"])
def test_bathymetry_layouts_give_positive_down_depth_and_land(files, product):
    grid = build_grid(sources(files["oscar_v2"], files[product], BBOX, cell_size_m=2000.0))
    island = np.hypot(grid.lat - ISLAND[0], (grid.lon - ISLAND[1]) * np.cos(np.radians(23))) < ISLAND[2] * 0.7
    assert island.any() and not grid.water[island].any()
    clear = np.hypot(grid.lat - ISLAND[0], (grid.lon - ISLAND[1]) * np.cos(np.radians(23))) > ISLAND[2] + 0.15
    expected = 3000.0 + 200.0 * (grid.lat - 23)
    # the shallowest sample of a cell lies within the cell (at most ~1.3 km, 0.013° north of the centre)
    # or, for coarse sources, among the four around it (at most one source step south)
    assert np.all(grid.depth[clear] <= expected[clear] + 200.0 * 0.013)
    assert np.all(grid.depth[clear] >= expected[clear] - 200.0 * 0.15)


def test_a_cell_with_any_land_sample_is_land(files, tmp_path):
    tiny = (23.0, 123.0, 0.004)  # a 0.4 km rock: smaller than a 2 km cell

    def rock(lat, lon):
        hit = np.hypot(lat - tiny[0], (lon - tiny[1]) * np.cos(np.radians(23))) < tiny[2]
        return np.where(hit, -5.0, 3000.0)

    bathy = layouts.gebco(tmp_path / "rock.nc", rock, lat=(21.5, 24.5), lon=(121.5, 124.5), arcsec=15)
    grid = build_grid(sources(files["oscar_v2"], bathy, BBOX, cell_size_m=2000.0))
    d = np.hypot(grid.lat - tiny[0], (grid.lon - tiny[1]) * np.cos(np.radians(23))) * 111.0
    assert (~grid.water).sum() >= 1
    assert not grid.water[np.unravel_index(np.argmin(d), d.shape)]
    assert np.all(grid.water[d > 3.0])


def test_oscar_v1_nan_land_is_land_without_a_fill(tmp_path, files):
    def with_land(lat, lon):
        e, n = east_north(lat, lon)
        land = (lat > 22.9) & (lon < 122.9)
        return np.where(land, np.nan, e), np.where(land, np.nan, n)

    currents = layouts.oscar_v1(tmp_path / "oscar_vel.nc", with_land)
    grid = build_grid(sources(currents, files["gebco"], BBOX, cell_size_m=2000.0, fill_currents="none"))
    deep_land = (grid.lat > 22.9 + 0.34) & (grid.lon < 122.9 - 0.34)
    assert deep_land.any() and not grid.water[deep_land].any()


def test_box_across_the_antimeridian(tmp_path):
    lat = np.arange(-30, -19.9, 0.25)
    lon = np.arange(0.0, 360.0, 0.25)
    currents = layouts.oscar_v2(tmp_path / "o.nc", lambda la, lo: (0.2 + 0 * la, 0.1 + 0 * la), lat=lat, lon=lon)
    bathy = layouts.etopo1(tmp_path / "e.grd", lambda la, lo: 4000.0 + 0 * la)
    for bbox in ((178.0, -26.0, -178.0, -24.0), (178.0, -26.0, 182.0, -24.0)):
        grid = build_grid(sources(currents, bathy, bbox, cell_size_m=5000.0))
        assert grid.water.all()
        assert grid.cols > 70  # 4 degrees of longitude at 25°S is about 400 km
        assert np.nanmax(grid.lon) > 179 and np.nanmin(grid.lon) < -179


def test_copernicus_depth_level_and_depth_mean(tmp_path, files):
    decay = 300.0
    currents = layouts.copernicus(tmp_path / "c.nc", east_north, lambda z: np.exp(-z / decay))
    surface = build_grid(sources(currents, files["gebco"], BBOX, cell_size_m=4000.0))
    at = build_grid(sources(currents, files["gebco"], BBOX, cell_size_m=4000.0, current_depth="150"))
    mean = build_grid(sources(currents, files["gebco"], BBOX, cell_size_m=4000.0, current_depth="mean:400"))
    w = surface.water
    ratio_at = np.median(at.u[w] / surface.u[w])
    ratio_mean = np.median(mean.u[w] / surface.u[w])
    top = np.exp(-0.494025 / decay)
    assert ratio_at == pytest.approx(np.exp(-150 / decay) / top, rel=0.01)
    exact_mean = decay * (1 - np.exp(-400 / decay)) / 400
    assert ratio_mean == pytest.approx(exact_mean / top, rel=0.01)


def test_time_selection_nearest_and_linear(tmp_path, files):
    def changing(lat, lon, i):
        e, n = east_north(lat, lon)
        return e + 0.1 * i, n

    currents = layouts.copernicus(tmp_path / "t.nc", changing, lambda z: np.ones_like(z),
                                  hours=(579144.0, 579168.0, 579192.0))
    base = build_grid(sources(currents, files["gebco"], BBOX, cell_size_m=4000.0))
    near = build_grid(sources(currents, files["gebco"], BBOX, cell_size_m=4000.0, time="2016-01-27T05:00:00Z"))
    lin = build_grid(sources(currents, files["gebco"], BBOX, cell_size_m=4000.0, time="2016-01-27T06:00:00Z",
                             time_interp="linear"))
    w = base.water
    east = lambda g: np.hypot(g.u, g.v)  # noqa: E731
    assert base.time == "2016-01-26T00:00:00Z" and near.time == "2016-01-27T00:00:00Z"
    assert np.median(lin.u[w] - base.u[w]) == pytest.approx(0.125, abs=2e-3)
    assert np.median(east(near)[w]) > np.median(east(base)[w])
    with pytest.raises(GlidermissionError, match="outside"):
        build_grid(sources(currents, files["gebco"], BBOX, cell_size_m=4000.0, time="2017-01-01"))


def test_the_reader_returns_just_the_window_south_first(files):
    """A global file (stored longitude-first) gives back only the samples covering the extent."""
    from glidermission.ocean.currents import read_currents
    from glidermission.ocean.select import Extent

    field = read_currents(files["oscar_v2"], Extent(22.0, 24.0, 122.0, 124.0, lon_base=-60.0))
    assert field.values[0].shape == (9, 9)
    assert field.lat[0] == 22.0 and field.lat[-1] == 24.0 and field.lon[0] == 122.0 and field.lon[-1] == 124.0
    lon2, lat2 = np.meshgrid(field.lon, field.lat)
    np.testing.assert_allclose(field.values[0], east_north(lat2, lon2)[0], atol=1e-6)
    with netCDF4.Dataset(files["oscar_v2"]) as ds:
        assert ds["u"].shape == (1, 1440, 719)


def test_grid_command_writes_a_native_file_with_lat_lon_crs(tmp_path, files):
    out = tmp_path / "grid.nc"
    result = run_cli("grid", "--currents", files["hycom"], "--bathymetry", files["gebco"], "--bbox",
                     ",".join(map(str, BBOX)), "--cell-size", "2000", "--out", out)
    assert result.returncode == 0, result.stderr
    with netCDF4.Dataset(out) as ds:
        assert ds["u"].dimensions == ("y", "x") and ds["lat"].dimensions == ("y", "x")
        assert ds.crs == aeqd_crs(BBOX) and ds.cell_size_m == 2000.0
    plan_dir = tmp_path / "p"
    planned = run_cli("plan", "--grid", out, "--start", "22.5,122.3", "--goal", "23.6,123.8", "--speed", "0.4",
                      "--out", plan_dir, "--formats", "json")
    assert planned.returncode == 0, planned.stderr
    direct = run_cli("plan", "--currents", files["hycom"], "--bathymetry", files["gebco"], "--bbox",
                     ",".join(map(str, BBOX)), "--cell-size", "2000", "--start", "22.5,122.3", "--goal",
                     "23.6,123.8", "--speed", "0.4", "--out", tmp_path / "q", "--formats", "json")
    assert direct.returncode == 0, direct.stderr
    a = json.loads((plan_dir / "plan.json").read_text())
    b = json.loads((tmp_path / "q" / "plan.json").read_text())
    assert a["path_cells"] == b["path_cells"] and a["travel_time_s"] == pytest.approx(b["travel_time_s"])


def test_cm_per_second_is_converted(tmp_path, files):
    import shutil

    path = tmp_path / "cms.nc"
    shutil.copy(files["oscar_v2"], path)
    with netCDF4.Dataset(path, "a") as ds:
        for name in ("u", "v"):
            ds[name].set_auto_maskandscale(False)
            data = ds[name][:]
            ds[name][:] = np.where(data == -999.0, data, data * 100.0)
            ds[name].units = "cm/s"
    metres = build_grid(sources(files["oscar_v2"], files["gebco"], BBOX, cell_size_m=4000.0))
    centis = build_grid(sources(path, files["gebco"], BBOX, cell_size_m=4000.0))
    w = metres.water
    np.testing.assert_allclose(centis.u[w], metres.u[w], rtol=1e-5, atol=1e-7)


def test_cf_depth_positive_down_needs_no_sign_flip(tmp_path, files):
    path = tmp_path / "depth.nc"
    lat = np.arange(21.5, 24.5, 0.02)
    lon = np.arange(121.5, 124.5, 0.02)
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("lat", lat.size)
        ds.createDimension("lon", lon.size)
        ds.createVariable("lat", "f8", ("lat",))[:] = lat
        ds["lat"].units = "degrees_north"
        ds.createVariable("lon", "f8", ("lon",))[:] = lon
        ds["lon"].units = "degrees_east"
        var = ds.createVariable("sea_floor", "f4", ("lat", "lon"))
        var.standard_name = "sea_floor_depth_below_sea_surface"
        var.units = "m"
        var[:] = np.full((lat.size, lon.size), 1234.0)
    grid = build_grid(sources(files["oscar_v2"], path, BBOX, cell_size_m=4000.0))
    assert np.allclose(grid.depth[grid.water], 1234.0) and grid.water.mean() > 0.9


def test_another_projection_rotates_the_currents_by_its_convergence(files):
    grid = build_grid(sources(files["oscar_v2"], files["gebco"], BBOX, cell_size_m=4000.0, crs="EPSG:32651"))
    assert grid.crs == "EPSG:32651"
    gx, gy = expected_grid_current(grid)
    w = grid.water
    assert np.abs(grid.u[w] - gx[w]).max() < 1e-5 and np.abs(grid.v[w] - gy[w]).max() < 1e-5
    gamma = pyproj.Proj(grid.crs).get_factors(grid.lon, grid.lat).meridian_convergence
    assert np.abs(gamma).max() > 0.3  # UTM 51N is off true north here (0.4°): the rotation matters at 1e-5


@pytest.mark.parametrize(("bbox", "cell"), [((-44.0, -19.0, -1.0, 24.0), 4000.0), ((-30.0, 55.0, 30.0, 80.0), 2000.0)])
def test_a_large_grid_turns_its_currents_by_proj_s_convergence_from_a_lattice(bbox, cell):
    """Above a million cells the convergence comes from every few cells, spread between: within 1e-5 rad of PROJ's
    own meridian convergence everywhere (the second box, wide and far north, needs a finer lattice than the first)."""
    from glidermission.ocean.geo import EXACT_POINTS, Projection, aeqd_crs
    from glidermission.ocean.regrid import grid_frame

    projection = Projection(aeqd_crs(bbox))
    frame = grid_frame(bbox, cell, projection)
    assert frame.lat.size > EXACT_POINTS
    c, s = frame.rotation
    every = (slice(None, None, 5), slice(None, None, 5))
    gamma = np.radians(pyproj.Proj(projection.crs).get_factors(frame.lon[every], frame.lat[every],
                                                               ).meridian_convergence)
    assert np.abs(np.arctan2(s[every], c[every]) - gamma).max() < 1e-5
    assert np.abs(gamma).max() > 0.1 and np.allclose(np.hypot(c, s), 1.0)


@pytest.mark.parametrize(("bbox", "cell"), [((-44.0, -19.0, -1.0, 24.0), 4000.0), ((-30.0, 55.0, 30.0, 80.0), 2000.0)])
def test_a_large_grid_s_cell_centres_are_where_proj_puts_them(bbox, cell):
    """Above a million cells their latitudes and longitudes come from a lattice spread by splines: within 1e-7°
    (about a centimetre) of pyproj's inverse of every cell centre, on the basin and on the wide far-north box."""
    from glidermission.ocean.geo import EXACT_POINTS, Projection, aeqd_crs
    from glidermission.ocean.regrid import grid_frame

    projection = Projection(aeqd_crs(bbox))
    frame = grid_frame(bbox, cell, projection)
    assert frame.lat.size > EXACT_POINTS
    inverse = pyproj.Transformer.from_crs(aeqd_crs(bbox), "EPSG:4326", always_xy=True)
    lon, lat = inverse.transform(*np.meshgrid(frame.x, frame.y))
    assert np.abs(frame.lat - lat).max() < 1e-7
    assert np.abs((frame.lon - lon + 180.0) % 360.0 - 180.0).max() < 1e-7
    assert frame.lon.min() >= frame.extent.lon_base and frame.lon.max() < frame.extent.lon_base + 360.0


# Currents on curvilinear grids (NEMO's and ROMS's 2-D latitude/longitude): the linear field comes back exactly on
# the mission's cells, through a coastal gap and over time; what cannot be taken as east and north is refused.

@pytest.fixture(scope="module")
def flat(tmp_path_factory):
    return layouts.gebco(tmp_path_factory.mktemp("curvi") / "gebco_flat.nc", lambda la, lo: 3000.0 + 0 * la)


def test_a_gap_round_an_island_is_filled_and_the_rest_comes_back_exactly(tmp_path, flat):
    """NaN round (23.0, 123.0) in the product: the cells there are filled from the nearest values (the field is
    there, but not the product's); two product steps away from it the analytic field, to float32."""
    def holed(lat, lon):
        e, n = east_north(lat, lon)
        gap = np.hypot(lat - 23.0, (lon - 123.0) * np.cos(np.radians(23.0))) < 0.2
        return np.where(gap, np.nan, e), np.where(gap, np.nan, n)

    grid = build_grid(sources(layouts.nemo(tmp_path / "nemo.nc", holed), flat, BBOX, cell_size_m=2000.0))
    gx, gy = expected_grid_current(grid)
    far = np.hypot(grid.lat - 23.0, (grid.lon - 123.0) * np.cos(np.radians(23.0))) > 0.45
    assert grid.water.all() and grid.filled_cells > 50 and not grid.filled[far].any()
    assert np.abs(grid.u[far] - gx[far]).max() < 1e-6 and np.abs(grid.v[far] - gy[far]).max() < 1e-6
    assert np.isfinite(grid.u).all() and np.isfinite(grid.v).all()


def test_a_series_on_a_curvilinear_grid_is_every_snapshot(tmp_path, flat):
    """Three hourly snapshots of a field that grows with time, --time-varying: each snapshot on the cells is the
    analytic one, to the packing's step."""
    def growing(lat, lon, hour):
        e, n = east_north(lat, lon)
        return e * (1.0 + 0.5 * hour), n * (1.0 + 0.5 * hour)

    currents = layouts.nemo(tmp_path / "nemo.nc", growing, hours=(0.0, 1.0, 2.0))
    grid = build_grid(sources(currents, flat, BBOX, cell_size_m=4000.0, time_varying=True))
    assert grid.series is not None and list(grid.series.times_s) == [0.0, 3600.0, 7200.0]
    gx, gy = expected_grid_current(grid)
    for k in range(3):
        u, v = grid.series.snapshot(k)
        step = grid.series.scale
        assert np.abs(u - gx * (1.0 + 0.5 * k)).max() <= step and np.abs(v - gy * (1.0 + 0.5 * k)).max() <= step


def test_what_cannot_be_taken_as_east_and_north_is_refused(tmp_path, flat):
    bbox = ",".join(str(b) for b in BBOX)
    common = ("--bathymetry", str(flat), "--bbox", bbox, "--cell-size", "4000")
    plain = layouts.nemo(tmp_path / "plain.nc", east_north, names=("u", "v"), standard=False)
    said = one_line(invoke("grid", "--currents", plain, *common, "--out", tmp_path / "a.nc"))
    assert "curvilinear grid" in said and "--currents-var" in said and not (tmp_path / "a.nc").exists()
    named = invoke("grid", "--currents", plain, *common, "--currents-var", "u,v", "--out",
                    tmp_path / "b.nc")
    assert named.returncode == 0, named.stderr
    staggered = layouts.roms(tmp_path / "stag.nc", east_north, staggered=True, angle=False)
    said = one_line(invoke("grid", "--currents", staggered, *common, "--out", tmp_path / "c.nc"))
    assert "staggered" in said and "u_eastward" in said
    roms = layouts.roms(tmp_path / "roms.nc", east_north)
    said = one_line(invoke("grid", "--currents", roms, *common, "--current-depth", "10", "--out", tmp_path / "d.nc"))
    assert "follow the terrain" in said and not (tmp_path / "d.nc").exists()


def test_a_box_too_large_for_the_curvilinear_currents_spacing_is_refused(tmp_path, flat, monkeypatch):
    """Moved onto a regular grid at their own spacing, fine currents over a large box would take more memory than
    a plan: refused, with the count, before anything is allocated."""
    from glidermission.errors import OptionError
    from glidermission.ocean import curvilinear

    monkeypatch.setattr(curvilinear, "MAX_POINTS", 100)  # the 9 km layout over BBOX holds about 24 x 27 points
    with pytest.raises(OptionError, match="smaller --bbox"):
        build_grid(sources(layouts.nemo(tmp_path / "nemo.nc", east_north), flat, BBOX, cell_size_m=4000.0))


def test_roms_staggered_u_and_v_are_averaged_onto_its_points_and_turned_east_and_north(tmp_path, flat):
    """Only u and v, along a grid turned 20° from east, on their own points either side of the rho points: the
    field linear in latitude and longitude comes back on the cells (averaging two points of a near-linear grid
    gives the value between them to within 1e-6 m/s)."""
    grid = build_grid(sources(layouts.roms(tmp_path / "roms.nc", east_north, staggered=True), flat, BBOX,
                              cell_size_m=2000.0))
    gx, gy = expected_grid_current(grid)
    assert grid.water.all()
    assert np.abs(grid.u - gx).max() < 2e-6 and np.abs(grid.v - gy).max() < 2e-6



def linear_in_depth(lat, lon, depth):
    """The field linear in latitude and longitude at 60 m, changing by 1e-3 and -2e-3 m/s a metre below it."""
    e, n = east_north(lat, lon)
    return e + 1e-3 * (depth - 60.0), n - 2e-3 * (depth - 60.0)


@pytest.mark.parametrize(("vtransform", "staggered", "tolerance"), [(1, False, 1e-6), (2, False, 1e-6),
                                                                    (2, True, 2e-5)])
def test_roms_current_at_a_depth_is_taken_in_each_column_of_its_terrain_following_levels(tmp_path, flat,
                                                                                          vtransform, staggered,
                                                                                          tolerance):
    """A profile linear in depth about 60 m, with a sea floor of 150-550 m and a free surface of ±0.3 m: 60 m is
    another pair of levels in each column; interpolated between them, each column gives the field linear in
    latitude and longitude, which comes back on the cells to 1e-6 m/s. Depths from the other formula, without the
    free surface or with one sea floor for every column would be off by decimetres to metres: 1e-3 m/s a metre.
    A staggered pair's levels lie at the mean depth of the rho points either side (as ROMS places them): averaged
    onto the rho points, to 2e-5 m/s (measured 6e-6; the free surface left out gives 5e-4)."""
    roms = layouts.roms(tmp_path / "roms.nc", east_north, staggered=staggered, profile=linear_in_depth,
                        vtransform=vtransform)
    grid = build_grid(sources(roms, flat, BBOX, cell_size_m=4000.0, current_depth="60"))
    gx, gy = expected_grid_current(grid)
    assert grid.water.all()
    assert np.abs(grid.u - gx).max() < tolerance and np.abs(grid.v - gy).max() < tolerance


def test_a_depth_below_every_column_s_sea_floor_or_without_one_is_refused(tmp_path, flat):
    roms = layouts.roms(tmp_path / "roms.nc", east_north, profile=linear_in_depth)
    common = ("--currents", roms, "--bathymetry", flat, "--bbox", ",".join(map(str, BBOX)), "--cell-size", "4000")
    said = one_line(invoke("grid", *common, "--current-depth", "2000", "--out", tmp_path / "deep.nc"))
    assert "below the sea floor of every column" in said and "mean:2000" in said
    assert not (tmp_path / "deep.nc").exists()
    with netCDF4.Dataset(roms, "a") as ds:
        ds["h"][:] = np.nan
    said = one_line(invoke("grid", *common, "--current-depth", "mean:100", "--out", tmp_path / "unknown.nc"))
    assert "'h' has no value in the box" in said and not (tmp_path / "unknown.nc").exists()


def _column_oracle(depths: np.ndarray, values: np.ndarray, seabed: float, request: str) -> float:
    """A column's current at a depth (np.interp over its levels, held beyond them; none under the sea floor), or
    averaged from the surface down to it (the held profile integrated exactly between its knots)."""
    order = np.argsort(depths)
    d, f = depths[order], values[order]
    target = float(request.split(":")[-1])
    if not request.startswith("mean:"):
        return float(np.interp(target, d, f)) if target <= seabed else np.nan
    end = min(target, seabed)
    knots = np.unique(np.concatenate([[0.0, end], d[d < end]]))
    return float(np.trapezoid(np.interp(knots, d, f), knots) / end)


@pytest.mark.parametrize("kind", ["ocean_sigma_coordinate", "ocean_s_coordinate", "ocean_s_coordinate_g1",
                                  "ocean_s_coordinate_g2"])
@pytest.mark.parametrize("request_", ["40", "100", "mean:120", "mean:5000"])
def test_a_depth_on_terrain_following_levels_is_each_column_s_own(tmp_path, kind, request_):
    """On a CF product's own points, a sea floor of 40-415 m and a curved profile: the current at a depth is the
    column's own interpolation (none where the sea floor is above it: 100 m on the shallow side), and a depth
    average the column's own integral down to the depth or to its sea floor (mean:5000, the whole column),
    with each level's depth from CF's formula of its kind."""
    from glidermission.ocean.currents import read_currents
    from glidermission.ocean.select import Extent

    def profile(lat, lon, depth):
        return (0.2 + 0.3 * np.exp(-depth / 80.0) + 0.01 * (lat - 23),
                -0.1 * np.cos(depth / 50.0) + 0.02 * (lon - 123))

    def seabed(lat, lon):
        return 40.0 + 250.0 * (lat - 22.2)

    def surface(lat, lon):
        return 0.5 * np.sin(4.0 * lon)

    path = layouts.sigma_product(tmp_path / "sigma.nc", kind, profile, seabed, surface)
    field = read_currents(path, Extent(22.3, 23.7, 122.3, 123.7, lon_base=-60.0), current_depth=request_)
    with netCDF4.Dataset(path) as ds:
        s, c, hc, a, b = (np.asarray(ds[name][:], dtype=float) for name in ("lev", "Cs", "hc", "a", "b"))
    lon2, lat2 = np.meshgrid(field.lon, field.lat)
    h, eta = seabed(lat2, lon2), surface(lat2, lon2)
    depths = layouts.terrain_depths(kind, s, h, eta, c, float(hc), float(a), float(b))
    east, north = profile(lat2, lon2, depths)
    for got, levels in zip(field.values, (east, north)):
        want = np.array([[_column_oracle(depths[:, i, j], levels[:, i, j], h[i, j], request_)
                          for j in range(h.shape[1])] for i in range(h.shape[0])])
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12, equal_nan=True)
    assert np.isnan(field.values[0]).any() == (request_ == "100")
