"""Writers of the real products' NetCDF layouts (names, dims, order, attributes, quirks).

Each follows the layout table of shared/reference/ocean-data-formats.md, written with netCDF4
directly so that the package's readers are tested on files they did not write. A field is given
as functions of (lat, lon) in degrees returning east/north current (m/s) or depth (m, positive down).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import netCDF4
import numpy as np

Field = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
Depth = Callable[[np.ndarray, np.ndarray], np.ndarray]


def _grid(lat, lon):
    lon2, lat2 = np.meshgrid(((np.asarray(lon) + 180) % 360) - 180, lat)
    return lat2, lon2


def oscar_v1(path: Path, field: Field, days: tuple[int, ...] = (8513,)) -> Path:
    """OSCAR v1 1/3°: lat 80 → −80 descending, lon 20..420 with a repeated seam, NaN land."""
    lat = np.linspace(80, -80, 481)
    lon = np.linspace(20, 420, 1201)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        ds.createDimension("time", len(days))
        ds.createDimension("depth", 1)
        ds.createDimension("latitude", lat.size)
        ds.createDimension("longitude", lon.size)
        t = ds.createVariable("time", "i4", ("time",))
        t.units = "day since 1992-10-05 00:00:00"
        t[:] = days
        y = ds.createVariable("year", "f4", ("time",))
        y.units = "time in years"
        y[:] = [1992.76 + d / 365.25 for d in days]
        d = ds.createVariable("depth", "f4", ("depth",))
        d.units = "meter"
        d[:] = [15.0]
        la = ds.createVariable("latitude", "f8", ("latitude",))
        la.units = "degrees-north"
        la[:] = lat
        lo = ds.createVariable("longitude", "f8", ("longitude",))
        lo.units = "degrees-east"
        lo[:] = lon
        lat2, lon2 = _grid(lat, lon)
        for k, name in enumerate(("u", "v")):
            var = ds.createVariable(name, "f8", ("time", "depth", "latitude", "longitude"), zlib=True)
            var.units = "meter/sec"
            var.missing_value = np.nan
            var.long_name = "Ocean Surface Zonal Currents" if name == "u" else "Ocean Surface Meridional Currents"
            for i in range(len(days)):
                var[i, 0] = field(lat2, lon2, i)[k] if _takes_time(field) else field(lat2, lon2)[k]
    return path


def _takes_time(field) -> bool:
    return field.__code__.co_argcount >= 3


def oscar_v2(path: Path, field: Field, day: float = 9521.0, calendar: str = "julian",
             lat: np.ndarray | None = None, lon: np.ndarray | None = None) -> Path:
    """OSCAR v2.0 0.25° daily: stored (time, longitude, latitude); coords lat/lon on dims latitude/longitude."""
    lat = np.arange(-89.75, 89.76, 0.25) if lat is None else lat
    lon = np.arange(0.0, 360.0, 0.25) if lon is None else lon
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        ds.createDimension("time", 1)
        ds.createDimension("longitude", lon.size)
        ds.createDimension("latitude", lat.size)
        t = ds.createVariable("time", "f8", ("time",))
        t.units = "days since 1990-01-01"
        t.calendar = calendar
        t[:] = [day]
        la = ds.createVariable("lat", "f4", ("latitude",))
        la.units = "degrees_north"
        la.standard_name = "latitude"
        la[:] = lat
        lo = ds.createVariable("lon", "f4", ("longitude",))
        lo.units = "degrees_east"
        lo.standard_name = "longitude"
        lo[:] = lon
        lat2, lon2 = _grid(la[:].astype(float), lo[:].astype(float))
        east, north = field(lat2, lon2)
        for name, std, data in (("u", "eastward_sea_water_velocity", east), ("v", "northward_sea_water_velocity",
                                                                               north)):
            var = ds.createVariable(name, "f4", ("time", "longitude", "latitude"), fill_value=-999.0, zlib=True)
            var.units = "m s-1"
            var.standard_name = std
            var[0] = np.where(np.isfinite(data), data, -999.0).T
        for name in ("ug", "vg"):
            var = ds.createVariable(name, "f4", ("time", "longitude", "latitude"), fill_value=-999.0)
            var.units = "m s-1"
    return path


def _levels(n: int, top: float, bottom: float) -> np.ndarray:
    return np.geomspace(top, bottom, n)


def copernicus(path: Path, field: Field, profile: Callable[[np.ndarray], np.ndarray],
               lat=(18.0, 28.0), lon=(118.0, 128.0), step=1 / 12, hours: tuple[float, ...] = (579144.0,)) -> Path:
    """Copernicus global physics: uo/vo packed int16 (scale 0.0006103702, fill −32767), 50 levels."""
    lats = np.arange(lat[0], lat[1] + step / 2, step)
    lons = np.arange(lon[0], lon[1] + step / 2, step)
    depths = _levels(50, 0.494025, 5727.917)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        for name, n in (("time", len(hours)), ("depth", 50), ("latitude", lats.size), ("longitude", lons.size)):
            ds.createDimension(name, n)
        t = ds.createVariable("time", "f8", ("time",))
        t.units = "hours since 1950-01-01"
        t[:] = hours
        d = ds.createVariable("depth", "f4", ("depth",))
        d.units = "m"
        d.positive = "down"
        d.standard_name = "depth"
        d[:] = depths
        la = ds.createVariable("latitude", "f4", ("latitude",))
        la.units = "degrees_north"
        la[:] = lats
        lo = ds.createVariable("longitude", "f4", ("longitude",))
        lo.units = "degrees_east"
        lo[:] = lons
        lat2, lon2 = _grid(la[:].astype(float), lo[:].astype(float))
        shape = profile(depths.astype(np.float32).astype(float))
        for k, (name, std) in enumerate((("uo", "eastward_sea_water_velocity"),
                                         ("vo", "northward_sea_water_velocity"))):
            var = ds.createVariable(name, "i2", ("time", "depth", "latitude", "longitude"), fill_value=-32767,
                                    zlib=True)
            var.scale_factor = 0.0006103702
            var.add_offset = 0.0
            var.units = "m s-1"
            var.standard_name = std
            for i in range(len(hours)):
                surface = field(lat2, lon2, i)[k] if _takes_time(field) else field(lat2, lon2)[k]
                var[i] = shape[:, None, None] * surface[None]
    return path


def hycom(path: Path, field: Field, lat=(18.0, 28.0), lon=(118.0, 128.0), step=0.08) -> Path:
    """HYCOM GOFS 3.1: water_u/water_v int16, scale 0.001, fill −30000, lon 0..360, a `tau` variable."""
    lats = np.arange(lat[0], lat[1] + step / 2, step)
    lons = np.arange(lon[0], lon[1] + step / 2, step) % 360
    depths = np.array([0, 2, 4, 6, 8, 10, 12, 15, 20, 25, 30, 35, 40, 45, 50, 60, 70, 80, 90, 100, 125, 150, 200,
                       250, 300, 350, 400, 500, 600, 700, 800, 900, 1000, 1250, 1500, 2000, 2500, 3000, 4000, 5000],
                      dtype=float)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        for name, n in (("time", 1), ("depth", depths.size), ("lat", lats.size), ("lon", lons.size)):
            ds.createDimension(name, n)
        t = ds.createVariable("time", "f8", ("time",))
        t.units = "hours since 2000-01-01 00:00:00"
        t.calendar = "gregorian"
        t[:] = [140856.0]
        tau = ds.createVariable("tau", "f8", ("time",))
        tau.units = "hours since analysis"
        tau.time_origin = "2016-01-26 00:00:00"
        tau[:] = [0.0]
        d = ds.createVariable("depth", "f8", ("depth",))
        d.units = "m"
        d.positive = "down"
        d[:] = depths
        la = ds.createVariable("lat", "f8", ("lat",))
        la.units = "degrees_north"
        la[:] = lats
        lo = ds.createVariable("lon", "f8", ("lon",))
        lo.units = "degrees_east"
        lo[:] = lons
        lat2, lon2 = _grid(lats, lons)
        east, north = field(lat2, lon2)
        for name, data in (("water_u", east), ("water_v", north)):
            var = ds.createVariable(name, "i2", ("time", "depth", "lat", "lon"), fill_value=-30000, zlib=True)
            var.missing_value = np.int16(-30000)
            var.scale_factor = 0.001
            var.add_offset = 0.0
            var.units = "m/s"
            var[0] = np.broadcast_to(data, (depths.size, *data.shape))
    return path


def gebco(path: Path, depth: Depth, lat=(18.0, 28.0), lon=(118.0, 128.0), arcsec=30.0) -> Path:
    """GEBCO regional download: NETCDF3_CLASSIC, int16 `elevation` (negative below sea level)."""
    step = arcsec / 3600.0
    lats = np.arange(lat[0] + step / 2, lat[1], step)
    lons = np.arange(lon[0] + step / 2, lon[1], step)
    with netCDF4.Dataset(path, "w", format="NETCDF3_CLASSIC") as ds:
        ds.createDimension("lat", lats.size)
        ds.createDimension("lon", lons.size)
        la = ds.createVariable("lat", "f8", ("lat",))
        la.units = "degrees_north"
        la.standard_name = "latitude"
        la[:] = lats
        lo = ds.createVariable("lon", "f8", ("lon",))
        lo.units = "degrees_east"
        lo.standard_name = "longitude"
        lo[:] = lons
        var = ds.createVariable("elevation", "i2", ("lat", "lon"), fill_value=-32767)
        var.units = "m"
        var.standard_name = "height_above_mean_sea_level"
        var.positive = "up"
        lat2, lon2 = _grid(lats, lons)
        var[:] = np.round(-depth(lat2, lon2)).astype(np.int16)
        ds.Conventions = "CF-1.6"
        ds.title = "The GEBCO_2024 Grid - a continuous terrain model for oceans and land at 15 arc-second intervals"
    return path


def etopo2022(path: Path, depth: Depth, lat=(18.0, 28.0), lon=(118.0, 128.0), arcsec=60.0) -> Path:
    """ETOPO 2022: float `z` (lat, lon), ascending, −180..180, negative below sea level."""
    step = arcsec / 3600.0
    lats = np.arange(lat[0], lat[1] + step / 2, step)
    lons = np.arange(lon[0], lon[1] + step / 2, step)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        ds.createDimension("lat", lats.size)
        ds.createDimension("lon", lons.size)
        ds.createVariable("lat", "f8", ("lat",))[:] = lats
        ds["lat"].units = "degrees_north"
        ds.createVariable("lon", "f8", ("lon",))[:] = lons
        ds["lon"].units = "degrees_east"
        var = ds.createVariable("z", "f4", ("lat", "lon"), zlib=True)
        var.units = "meters"
        var.long_name = "z"
        lat2, lon2 = _grid(lats, lons)
        var[:] = -depth(lat2, lon2)
    return path


def etopo1(path: Path, depth: Depth, arcmin=6.0) -> Path:
    """ETOPO1 GMT grid (global, coarsened here): `z(y, x)`, grid-registered so ±180 both appear."""
    step = arcmin / 60.0
    x = np.linspace(-180, 180, int(round(360 / step)) + 1)
    y = np.linspace(-90, 90, int(round(180 / step)) + 1)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        ds.createDimension("x", x.size)
        ds.createDimension("y", y.size)
        vx = ds.createVariable("x", "f8", ("x",))
        vx.long_name = "Longitude"
        vx.units = "degrees"
        vx[:] = x
        vy = ds.createVariable("y", "f8", ("y",))
        vy.long_name = "Latitude"
        vy.units = "degrees"
        vy[:] = y
        var = ds.createVariable("z", "f4", ("y", "x"), zlib=True)
        var.long_name = "z"
        var.units = "m"
        lat2, lon2 = _grid(y, x)
        var[:] = -depth(lat2, lon2)
    return path


def _curvilinear(step_m: float, turn_deg: float, centre=(23.0, 123.0), half_m=160_000.0):
    """The points of a grid turned `turn_deg` from east, `step_m` apart, round `centre`: 2-D lat, lon placed by
    pyproj from an azimuthal equidistant frame (rows, columns)."""
    import pyproj

    n = int(2 * half_m / step_m) + 1
    j, i = np.mgrid[0:n, 0:n] * step_m - half_m
    turn = np.radians(turn_deg)
    x, y = i * np.cos(turn) - j * np.sin(turn), i * np.sin(turn) + j * np.cos(turn)
    to = pyproj.Transformer.from_crs(f"+proj=aeqd +lat_0={centre[0]} +lon_0={centre[1]} +datum=WGS84",
                                     "EPSG:4326", always_xy=True)
    lon, lat = to.transform(x, y)
    return lat, lon


def nemo(path: Path, field: Field, step_m: float = 9000.0, turn_deg: float = 30.0, hours: tuple[float, ...] = (0.0,),
         names: tuple[str, str] = ("uo", "vo"), standard: bool = True) -> Path:
    """NEMO on its own curvilinear grid, velocities turned to east/north: uo/vo (time_counter, y, x) float32 on
    nav_lat/nav_lon (y, x), time in seconds from 2016-01-26 by `hours` (a field of (lat, lon, hour) changes with
    them); `standard` False leaves out the velocities' standard names."""
    lat, lon = _curvilinear(step_m, turn_deg)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        ds.createDimension("time_counter", None)
        ds.createDimension("y", lat.shape[0])
        ds.createDimension("x", lat.shape[1])
        t = ds.createVariable("time_counter", "f8", ("time_counter",))
        t.units = "seconds since 1900-01-01 00:00:00"
        t.standard_name = "time"
        t[:] = 3662668800.0 + 3600.0 * np.asarray(hours)  # from 2016-01-26
        for name, values, units, role in (("nav_lat", lat, "degrees_north", "latitude"),
                                          ("nav_lon", lon, "degrees_east", "longitude")):
            var = ds.createVariable(name, "f4", ("y", "x"))
            var.units, var.standard_name = units, role
            var[:] = values
        la, lo = ds["nav_lat"][:].astype(float), ds["nav_lon"][:].astype(float)
        made = [ds.createVariable(name, "f4", ("time_counter", "y", "x"), fill_value=np.float32(1e20))
                for name in names]
        for var, role in zip(made, ("eastward_sea_water_velocity", "northward_sea_water_velocity")):
            var.units, var.coordinates = "m/s", "time_counter nav_lat nav_lon"
            if standard:
                var.standard_name = role
        for k, hour in enumerate(hours):
            for var, data in zip(made, field(la, lo, hour) if _takes_time(field) else field(la, lo)):
                var[k] = np.where(np.isfinite(data), data, 1e20)
    return path


def terrain_depths(kind: str, s, h, eta, c=None, hc=0.0, a=0.0, b=0.0) -> np.ndarray:
    """Depths (m, positive down) of terrain-following levels s[k] over columns of sea floor h and free surface eta,
    (levels, ...), written from CF 1.8 Appendix D."""
    s = np.asarray(s, dtype=float).reshape((-1,) + (1,) * np.ndim(h))
    c = None if c is None else np.asarray(c, dtype=float).reshape(s.shape)
    if kind == "ocean_sigma_coordinate":  # z = eta + sigma (depth + eta)
        z = eta + s * (h + eta)
    elif kind == "ocean_s_coordinate":  # z = eta (1 + s) + depth_c s + (depth - depth_c) C(s)
        stretch = (1 - b) * np.sinh(a * s) / np.sinh(a) + b * (np.tanh(a * (s + 0.5)) / (2 * np.tanh(0.5 * a)) - 0.5)
        z = eta * (1 + s) + hc * s + (h - hc) * stretch
    elif kind == "ocean_s_coordinate_g1":  # z = S + eta (1 + S / depth), S = depth_c s + (depth - depth_c) C
        big_s = hc * s + (h - hc) * c
        z = big_s + eta * (1 + big_s / h)
    else:  # g2: z = eta + (eta + depth) S, S = (depth_c s + depth C) / (depth_c + depth)
        z = eta + (eta + h) * (hc * s + h * c) / (hc + h)
    return -z


Profile = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]  # (lat, lon, depth)


def sigma_product(path: Path, kind: str, profile: Profile, seabed: Depth, surface: Depth, levels: int = 8) -> Path:
    """A CF product on a regular 0.1° lat/lon grid with terrain-following levels `lev` of `kind` (formula_terms
    naming h, zeta and the rest), u/v (time, lev, lat, lon) = `profile` at each level's depth."""
    lat, lon = np.arange(22.0, 24.01, 0.1), np.arange(122.0, 124.01, 0.1)
    lat2, lon2 = _grid(lat, lon)
    s = (np.arange(levels) - levels + 0.5) / levels  # -1 < s < 0, the surface last
    c = (1 - np.cosh(4 * s)) / (np.cosh(4) - 1)
    hc, a, b = 25.0, 5.0, 0.4
    h, eta = seabed(lat2, lon2), surface(lat2, lon2)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        for name, n in (("time", 1), ("lev", levels), ("lat", lat.size), ("lon", lon.size)):
            ds.createDimension(name, n)
        ds.createVariable("time", "f8", ("time",)).units = "hours since 2016-01-26 00:00:00"
        ds["time"][:] = [0.0]
        for name, values, units in (("lat", lat, "degrees_north"), ("lon", lon, "degrees_east")):
            var = ds.createVariable(name, "f8", (name,))
            var.units = units
            var[:] = values
        lev = ds.createVariable("lev", "f8", ("lev",))
        lev.standard_name, lev.positive = kind, "up"
        lev[:] = s
        terms = {"ocean_sigma_coordinate": "sigma: lev eta: zeta depth: h",
                 "ocean_s_coordinate": "s: lev eta: zeta depth: h a: a b: b depth_c: hc"}
        lev.formula_terms = terms.get(kind, "s: lev C: Cs eta: zeta depth: h depth_c: hc")
        ds.createVariable("Cs", "f8", ("lev",))[:] = c
        for name, value in (("hc", hc), ("a", a), ("b", b)):
            ds.createVariable(name, "f8", ())[...] = value
        ds.createVariable("h", "f8", ("lat", "lon"))[:] = h
        ds.createVariable("zeta", "f8", ("time", "lat", "lon"))[0] = eta
        east, north = profile(lat2, lon2, terrain_depths(kind, s, h, eta, c, hc, a, b))
        for name, standard, data in (("u", "eastward_sea_water_velocity", east),
                                     ("v", "northward_sea_water_velocity", north)):
            var = ds.createVariable(name, "f8", ("time", "lev", "lat", "lon"))
            var.units, var.standard_name = "m s-1", standard
            var[0] = data
    return path


def roms(path: Path, field: Field, step_m: float = 7000.0, turn_deg: float = -20.0, staggered: bool = False,
         angle: bool = True, profile: Profile | None = None, vtransform: int = 2) -> Path:
    """ROMS history: terrain-following s_rho levels, u_eastward/v_northward (ocean_time, s_rho, eta_rho, xi_rho) on
    lat_rho/lon_rho, the field at the surface level and other currents below; `staggered`: only u and v, along the
    grid's axes (xi turned `turn_deg` from east, as `angle` says unless left out) on their own u and v points
    (eta_u, xi_u), (eta_v, xi_v); `profile`: every level the profile at its depth, with the sea floor h, the free
    surface zeta and the formula_terms of ROMS's `vtransform` (CF's ocean_s_coordinate_g1 or g2)."""
    lat, lon = _curvilinear(step_m, turn_deg)
    ny, nx = lat.shape
    s = np.array([-0.9375, -0.8125, -0.5, -0.1875, -0.0625])
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        for name, n in (("ocean_time", 1), ("s_rho", s.size), ("eta_rho", ny), ("xi_rho", nx), ("eta_u", ny),
                        ("xi_u", nx - 1), ("eta_v", ny - 1), ("xi_v", nx)):
            ds.createDimension(name, n)
        t = ds.createVariable("ocean_time", "f8", ("ocean_time",))
        t.units = "seconds since 2016-01-01 00:00:00"
        t[:] = [25 * 86400.0]
        level = ds.createVariable("s_rho", "f8", ("s_rho",))
        level.standard_name, level.positive = "ocean_s_coordinate_g2", "up"
        level[:] = s
        for name, values, units in (("lat_rho", lat, "degree_north"), ("lon_rho", lon, "degree_east"),
                                    ("lat_u", 0.5 * (lat[:, 1:] + lat[:, :-1]), "degree_north"),
                                    ("lon_u", 0.5 * (lon[:, 1:] + lon[:, :-1]), "degree_east"),
                                    ("lat_v", 0.5 * (lat[1:] + lat[:-1]), "degree_north"),
                                    ("lon_v", 0.5 * (lon[1:] + lon[:-1]), "degree_east")):
            dims = {"rho": ("eta_rho", "xi_rho"), "u": ("eta_u", "xi_u"), "v": ("eta_v", "xi_v")}[name.split("_")[1]]
            var = ds.createVariable(name, "f8", dims)
            var.units = units
            var[:] = values
        depths = None  # of the levels at the rho points
        if profile is not None:
            level.standard_name = kind = f"ocean_s_coordinate_g{vtransform}"
            level.formula_terms = "s: s_rho C: Cs_r eta: zeta depth: h depth_c: hc"
            c, hc = (1 - np.cosh(4 * s)) / (np.cosh(4) - 1), 30.0
            h, zeta = 150.0 + 200.0 * (lat - 22.0), 0.3 * np.sin(3.0 * np.radians(lon) * 60.0)
            ds.createVariable("Cs_r", "f8", ("s_rho",))[:] = c
            ds.createVariable("hc", "f8", ())[...] = hc
            ds.createVariable("h", "f8", ("eta_rho", "xi_rho"))[:] = h
            ds.createVariable("zeta", "f8", ("ocean_time", "eta_rho", "xi_rho"))[0] = zeta
            depths = terrain_depths(kind, s, h, zeta, c, hc)
        if staggered:
            turn = np.radians(turn_deg)
            if angle:
                var = ds.createVariable("angle", "f8", ("eta_rho", "xi_rho"))
                var.units = "radians"
                var[:] = np.full((ny, nx), turn)
            for name, dims in (("u", ("eta_u", "xi_u")), ("v", ("eta_v", "xi_v"))):
                at = (ds[f"lat_{name}"][:], ds[f"lon_{name}"][:])
                if depths is None:
                    e, n = field(*at)
                else:  # ROMS's depths at u and v points: the mean of the rho points either side
                    e, n = profile(*at, 0.5 * (depths[..., 1:] + depths[..., :-1]) if name == "u" else
                                   0.5 * (depths[:, 1:] + depths[:, :-1]))
                along = e * np.cos(turn) + n * np.sin(turn) if name == "u" else -e * np.sin(turn) + n * np.cos(turn)
                var = ds.createVariable(name, "f4", ("ocean_time", "s_rho", *dims))
                var.units, var.standard_name = "meter second-1", f"sea_water_{'x' if name == 'u' else 'y'}_velocity"
                var[0] = np.broadcast_to(along, (s.size, *along.shape[-2:]))
            return path
        east, north = field(lat, lon)
        levels = [np.concatenate([np.full((s.size - 1, ny, nx), 0.9), data[None]]) for data in (east, north)]
        if depths is not None:
            levels = profile(lat, lon, depths)
        for name, standard, data in (("u_eastward", "eastward_sea_water_velocity", levels[0]),
                                     ("v_northward", "northward_sea_water_velocity", levels[1])):
            var = ds.createVariable(name, "f4", ("ocean_time", "s_rho", "eta_rho", "xi_rho"))
            var.units, var.standard_name = "meter second-1", standard
            var.coordinates = "lon_rho lat_rho s_rho ocean_time"
            var[0] = data  # the surface is the last level
    return path
