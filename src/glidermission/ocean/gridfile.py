"""The native grid-map NetCDF file (README, "Conventions"): a GridMap as it is, read and written with xarray."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputFileError
from ..files import write_all
from .gridmap import GridMap

REQUIRED = ("u", "v", "depth")


def _open(path: Path):
    import xarray as xr

    if not path.is_file():
        raise InputFileError(f"{path}: no such file; give the path of a grid-map NetCDF file")
    try:
        return xr.open_dataset(path, engine="netcdf4", decode_times=False)
    except Exception as exc:  # netCDF4 raises OSError/ValueError variants for non-NetCDF files
        raise InputFileError(
            f"{path}: not a readable NetCDF file ({type(exc).__name__}: {str(exc).splitlines()[0]}); "
            "give a grid-map file written by 'glidermission grid'"
        ) from None


def _axis(ds, name: str, path: Path) -> np.ndarray:
    if name not in ds.coords and name not in ds.variables:
        raise InputFileError(f"{path}: coordinate '{name}' is missing; a grid-map file needs x(x) and y(y) in metres")
    values = np.asarray(ds[name].values, dtype=float)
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


def read_grid(path: str | Path) -> GridMap:
    """Read a grid-map file, checking it against the documented layout."""
    path = Path(path)
    with _open(path) as ds:
        for name in REQUIRED:
            if name not in ds.data_vars:
                raise InputFileError(
                    f"{path}: variable '{name}' is missing; "
                    "a grid-map file needs u, v (m/s) and depth (m, positive down)"
                )
            if tuple(ds[name].dims) != ("y", "x"):
                raise InputFileError(f"{path}: variable '{name}' has dims {tuple(ds[name].dims)}, expected ('y', 'x')")
        x = _axis(ds, "x", path)
        y = _axis(ds, "y", path)
        attr = ds.attrs.get("cell_size_m")
        cell = _spacing(x, y, None if attr is None else float(attr), path)
        u, v, depth = (np.asarray(ds[n].values, dtype=np.float64) for n in REQUIRED)
        lat = np.asarray(ds["lat"].values, dtype=np.float64) if "lat" in ds.variables else None
        lon = np.asarray(ds["lon"].values, dtype=np.float64) if "lon" in ds.variables else None
        crs = ds.attrs.get("crs")
        time = ds.attrs.get("time")
    if (lat is not None and lat.shape != u.shape) or (lon is not None and lon.shape != u.shape):
        raise InputFileError(f"{path}: lat/lon must have dims ('y', 'x') like u and v")
    return GridMap(x=x, y=y, u=u, v=v, depth=depth, cell_size_m=cell, lat=lat, lon=lon,
                   crs=None if crs is None else str(crs), time=None if time is None else str(time))


def to_dataset(grid: GridMap):
    import xarray as xr

    data = {
        "u": (("y", "x"), grid.u, {"units": "m s-1", "long_name": "eastward current along grid x"}),
        "v": (("y", "x"), grid.v, {"units": "m s-1", "long_name": "northward current along grid y"}),
        "depth": (("y", "x"), grid.depth, {"units": "m", "positive": "down", "long_name": "water depth"}),
    }
    if grid.lat is not None and grid.lon is not None:
        data["lat"] = (("y", "x"), grid.lat, {"units": "degrees_north", "standard_name": "latitude"})
        data["lon"] = (("y", "x"), grid.lon, {"units": "degrees_east", "standard_name": "longitude"})
    attrs: dict[str, object] = {"cell_size_m": float(grid.cell_size_m), "Conventions": "CF-1.8",
                                "title": "glidermission grid map"}
    if grid.crs:
        attrs["crs"] = grid.crs
    if grid.time:
        attrs["time"] = grid.time
    coords = {"x": ("x", grid.x, {"units": "m", "long_name": "grid east"}),
              "y": ("y", grid.y, {"units": "m", "long_name": "grid north"})}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def save_grid(grid: GridMap, path: str | Path) -> None:
    """Write the grid-map file to `path` as it is (callers make it atomic)."""
    ds = to_dataset(grid)
    encoding = {name: {"zlib": True, "complevel": 4, "shuffle": True} for name in ds.data_vars}
    ds.to_netcdf(path, engine="netcdf4", format="NETCDF4", encoding=encoding)


def write_grid(grid: GridMap, path: str | Path) -> None:
    """Write the grid-map file atomically."""
    path = Path(path)
    write_all(path.parent, [(path.name, lambda tmp: save_grid(grid, tmp))])


def is_grid_file(path: str | Path) -> bool:
    """A grid-map file (u, v and depth over metric x, y) rather than a product on latitude and longitude."""
    path = Path(path)
    if not path.is_file():
        return False
    with _open(path) as ds:
        return all(name in ds.data_vars for name in REQUIRED) and "x" in ds.variables and "y" in ds.variables
