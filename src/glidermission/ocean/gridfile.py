"""The native grid-map NetCDF file (README, "Conventions"): a GridMap as it is, read and written with netCDF4."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputFileError
from ..files import write_file
from .gridmap import GridMap, check_size
from .origin import FileOrigin, file_stamp
from .plausible import at_cell, check_currents, check_depth
from .scratch import Scratch
from .series import LAND, SCALE, CurrentSeries, pack

REQUIRED = ("u", "v", "depth")
COMPRESS_ABOVE = 1_000_000  # cells


def _open(path: Path):
    """The file through netCDF4 itself: our own layout needs none of xarray's decoding (and starts faster)."""
    import netCDF4

    if not path.is_file():
        raise InputFileError(f"{path}: no such file; give the path of a grid-map NetCDF file")
    try:
        return netCDF4.Dataset(path)
    except Exception as exc:  # netCDF4 raises OSError/ValueError variants for non-NetCDF files
        raise InputFileError(
            f"{path}: not a readable NetCDF file ({type(exc).__name__}: {str(exc).splitlines()[0]}); "
            "give a grid-map file written by 'glidermission grid'"
        ) from None


def _values(var, index=slice(None)) -> np.ndarray:
    """A variable's values as float64, CF scale and offset applied, fill values (and masked cells) NaN."""
    var.set_auto_maskandscale(True)
    data = var[index]
    return np.ma.filled(np.ma.asarray(data, dtype=np.float64), np.nan)


def _axis(ds, name: str, path: Path) -> np.ndarray:
    if name not in ds.variables:
        raise InputFileError(f"{path}: coordinate '{name}' is missing; a grid-map file needs x(x) and y(y) in metres")
    values = _values(ds.variables[name])
    if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
        raise InputFileError(f"{path}: coordinate '{name}' must be a finite 1-D array")
    if values.size > 1 and not np.all(np.diff(values) > 0):
        raise InputFileError(f"{path}: coordinate '{name}' must be ascending (row 0 is the southernmost row)")
    return values


def _spacing(x: np.ndarray, y: np.ndarray, attr: float | None, path: Path) -> float:
    steps = np.concatenate([np.diff(x), np.diff(y)])
    if steps.size == 0:
        if attr is None:
            raise InputFileError(f"{path}: a 1×1 grid needs the global attribute cell_size_m")
        return attr
    size = float(np.median(steps))
    if not np.allclose(steps, size, rtol=1e-6, atol=1e-6):
        raise InputFileError(f"{path}: x and y must be evenly spaced with one cell size in both directions")
    if attr is not None and not np.isclose(attr, size, rtol=1e-6):
        raise InputFileError(
            f"{path}: attribute cell_size_m = {attr} disagrees with the coordinate spacing {size}; fix one of them"
        )
    return size


def _series(ds, path: Path, lead: tuple) -> CurrentSeries:
    """u, v over (time, y, x) with a CF time coordinate: the snapshots, seconds from the first."""
    import cftime

    from ..timing import iso_of

    if "time" not in ds.variables:
        raise InputFileError(f"{path}: u and v have a time dimension but there is no time coordinate")
    coord = ds.variables["time"]
    units = str(getattr(coord, "units", ""))
    if " since " not in units:
        raise InputFileError(f"{path}: time coordinate has units '{units}', expected '<unit> since <date>'")
    values = np.atleast_1d(_values(coord))
    if values.size > 1 and not np.all(np.diff(values) > 0):
        raise InputFileError(f"{path}: the time coordinate must be ascending")
    calendar = str(getattr(coord, "calendar", "standard"))
    try:
        dates = np.atleast_1d(cftime.num2date(values, units, calendar))
    except ValueError as exc:
        raise InputFileError(f"{path}: time coordinate units '{units}' cannot be read ({exc})") from None
    seconds = np.array([(d - dates[0]).total_seconds() for d in dates])
    store = Scratch((len(seconds), *ds.variables["u"].shape[-2:]))
    series = CurrentSeries(t0=iso_of(dates[0]), times_s=seconds, u=store.u, v=store.v, store=store)
    as_kept = all(_kept_packed(ds.variables[name]) for name in ("u", "v"))
    if as_kept:
        for name in ("u", "v"):
            ds.variables[name].set_auto_maskandscale(False)
    for i in range(len(seconds)):  # one snapshot at a time: never the whole series in floats
        if as_kept:
            store.u[i], store.v[i] = (ds.variables[name][(*lead, i)] for name in ("u", "v"))
        else:
            ui, vi = (_values(ds.variables[name], (*lead, i)) for name in ("u", "v"))
            check_currents(ui, vi, lambda at, i=i: f"{at_cell(at)} of snapshot {i}", str(path))
            store.u[i], store.v[i] = pack(ui, f"{path}: u"), pack(vi, f"{path}: v")
        series.release(i + 1)
    return series


def _kept_packed(var) -> bool:
    """Whether a variable holds its currents exactly as a series keeps them (as save_grid writes them): int16
    counts of SCALE, LAND for no current, nothing else masked. Those are read as they are, with no round trip
    through floats, and need no plausibility check: int16 counts of SCALE reach at most 6.6 m/s."""
    attrs = set(var.ncattrs())
    return (var.dtype == np.int16 and float(getattr(var, "scale_factor", 0.0)) == SCALE
            and float(getattr(var, "add_offset", 0.0)) == 0.0 and int(getattr(var, "_FillValue", 0)) == int(LAND)
            and not attrs & {"valid_min", "valid_max", "valid_range", "missing_value"})


MEMBER_DIMS = ("member", "realization", "number")


def _member_dim(ds) -> str | None:
    dims = tuple(ds.variables["u"].dimensions) if "u" in ds.variables else ()
    return dims[0] if dims and dims[0] in MEMBER_DIMS else None


def grid_members(path: str | Path) -> int:
    """How many members an ensemble grid-map file holds (1: not an ensemble)."""
    with _open(Path(path)) as ds:
        dim = _member_dim(ds)
        return 1 if dim is None else ds.dimensions[dim].size


def read_grid(path: str | Path, member: int | None = None, budget: int | None = None) -> GridMap:
    """Read a grid-map file, checking it against the documented layout (static, or u, v over time; one member of
    an ensemble, whose u, v lead with a member dimension) and its size against the memory (`budget`: bytes)."""
    path = Path(path)
    with _open(path) as ds:
        stamp = file_stamp(path)  # before anything is read: a file changed while it is read is not this grid
        for name in REQUIRED:
            if name not in ds.variables:
                raise InputFileError(
                    f"{path}: variable '{name}' is missing; "
                    "a grid-map file needs u, v (m/s) and depth (m, positive down)"
                )
        dim = _member_dim(ds)
        lead: tuple = ()
        if dim is not None:
            n = ds.dimensions[dim].size
            if member is None and n > 1:
                raise InputFileError(f"{path}: an ensemble of {n} members ('{dim}'); plan it with "
                                     "'glidermission ensemble'")
            if not 0 <= (member or 0) < n:
                raise InputFileError(f"{path}: no member {member}; the ensemble has members 0..{n - 1}")
            lead = (member or 0,)
        dims = {name: tuple(ds.variables[name].dimensions)[len(lead) if name != "depth" else 0:] for name in REQUIRED}
        timed = dims["u"] == ("time", "y", "x") and dims["v"] == ("time", "y", "x")
        for name in REQUIRED:
            if dims[name] != ("y", "x") and not (timed and name != "depth"):
                raise InputFileError(f"{path}: variable '{name}' has dims {dims[name]}, expected ('y', 'x')"
                                     + ("" if name == "depth" else " or ('time', 'y', 'x')"))
        check_size(ds.dimensions["x"].size, ds.dimensions["y"].size, ds.dimensions["time"].size if timed else 1,
                   f"{path}", "rebuild it with a coarser --cell-size or a smaller --bbox ('glidermission grid')",
                   budget)
        x = _axis(ds, "x", path)
        y = _axis(ds, "y", path)
        attr = getattr(ds, "cell_size_m", None)
        cell = _spacing(x, y, None if attr is None else float(attr), path)
        series = _series(ds, path, lead) if timed else None
        if series is None:
            u, v = (_values(ds.variables[name], lead) for name in ("u", "v"))
            check_currents(u, v, at_cell, str(path))
        else:
            u, v = series.snapshot(0)
        depth = _values(ds.variables["depth"])
        check_depth(depth, at_cell, str(path))
        lat = _values(ds.variables["lat"]) if "lat" in ds.variables else None
        lon = _values(ds.variables["lon"]) if "lon" in ds.variables else None
        crs = getattr(ds, "crs", None)
        time = series.t0 if series is not None else getattr(ds, "time", None)
        filled = _values(ds.variables["filled"]) > 0 if "filled" in ds.variables else None
        fill = getattr(ds, "current_fill", None)
        nogo = _values(ds.variables["nogo"]) > 0 if "nogo" in ds.variables else None
    if any(a is not None and a.shape != depth.shape for a in (lat, lon, filled, nogo)):
        raise InputFileError(f"{path}: lat, lon, filled and nogo must have dims ('y', 'x') like depth")
    grid = GridMap(x=x, y=y, u=u, v=v, depth=depth, cell_size_m=cell, lat=lat, lon=lon,
                   crs=None if crs is None else str(crs), time=None if time is None else str(time), series=series,
                   filled=filled, fill=None if fill is None else str(fill), nogo=nogo)
    if lead:  # one member of an ensemble is not the file
        return grid
    return grid.known_as(FileOrigin.of(path, stamp, grid))


def save_grid(grid: GridMap, path: str | Path) -> None:
    """Write the grid-map file to `path` as it is (callers make it atomic); a series snapshot by snapshot. A grid
    that is still the file it was read from is that file, copied."""
    if grid.origin is not None and grid.origin.copy_to(grid, Path(path)):
        return
    import netCDF4

    # deflate pays for large grids; a small one is written 10x faster as it is (a few MB)
    compress = {"zlib": True, "complevel": 4, "shuffle": True} if grid.rows * grid.cols > COMPRESS_ABOVE else {}
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        ds.createDimension("y", grid.rows)
        ds.createDimension("x", grid.cols)
        for name, values, long_name in (("x", grid.x, "grid east"), ("y", grid.y, "grid north")):
            var = ds.createVariable(name, "f8", (name,))
            var[:] = values
            var.units, var.long_name = "m", long_name
        series = grid.series
        if series is not None:
            ds.createDimension("time", len(series))
            t = ds.createVariable("time", "f8", ("time",))
            t[:] = series.times_s
            t.units = f"seconds since {series.t0.replace('T', ' ').rstrip('Z')}"
            t.calendar, t.standard_name = "standard", "time"
        for name, long_name in (("u", "eastward current along grid x"), ("v", "northward current along grid y")):
            if series is None:
                var = ds.createVariable(name, "f4", ("y", "x"), fill_value=np.float32(np.nan), **compress)
                var[:] = getattr(grid, name)  # float32, as the grid keeps them
            else:  # packed as kept (CF scale_factor), written as the counts themselves; a chunk holds one time, so
                # that a snapshot is written (and read) without re-packing its neighbours' chunks
                var = ds.createVariable(name, "i2", ("time", "y", "x"), fill_value=LAND,
                                        chunksizes=(1, min(grid.rows, 1024), min(grid.cols, 1024)), **compress)
                var.scale_factor = series.scale
                var.set_auto_maskandscale(False)
                for i, counts in enumerate(getattr(series, name)):
                    var[i] = counts
                    series.release(i + 1)
            var.units, var.long_name = "m s-1", long_name
        depth = ds.createVariable("depth", "f8", ("y", "x"), fill_value=np.nan, **compress)
        depth[:] = grid.depth
        depth.units, depth.positive, depth.long_name = "m", "down", "water depth"
        if grid.lat is not None and grid.lon is not None:
            for name, values, units, standard in (("lat", grid.lat, "degrees_north", "latitude"),
                                                  ("lon", grid.lon, "degrees_east", "longitude")):
                var = ds.createVariable(name, "f8", ("y", "x"), **compress)
                var[:] = values
                var.units, var.standard_name = units, standard
        if grid.filled is not None:
            var = ds.createVariable("filled", "i1", ("y", "x"), **compress)
            var[:] = grid.filled.astype(np.int8)
            var.long_name = "currents filled into the product's coastal gap (1) or the product's own (0)"
        if grid.fill is not None:
            ds.current_fill = grid.fill
        if grid.nogo is not None:
            var = ds.createVariable("nogo", "i1", ("y", "x"), **compress)
            var[:] = grid.nogo.astype(np.int8)
            var.long_name = "inside a no-go zone the plan avoids (1) or not (0)"
        ds.cell_size_m = float(grid.cell_size_m)
        ds.Conventions = "CF-1.8"
        ds.title = "glidermission grid map"
        if grid.crs:
            ds.crs = grid.crs
        if grid.time and series is None:
            ds.time = grid.time


def write_grid(grid: GridMap, path: str | Path) -> None:
    """Write the grid-map file atomically."""
    write_file(Path(path), lambda tmp: save_grid(grid, tmp))


def is_grid_file(path: str | Path) -> bool:
    """A grid-map file (u, v and depth over metric x, y) rather than a product on latitude and longitude."""
    path = Path(path)
    if not path.is_file():
        return False
    with _open(path) as ds:
        return all(name in ds.variables for name in (*REQUIRED, "x", "y"))
