"""Opening real NetCDF files and finding their axes, whatever each product calls them."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputFileError

LAT_NAMES = ("lat", "latitude", "nav_lat", "y")
LON_NAMES = ("lon", "longitude", "nav_lon", "x")
TIME_NAMES = ("time", "t", "ocean_time")
DEPTH_NAMES = ("depth", "lev", "z", "level", "deptht", "depthu")
MEMBER_NAMES = ("member", "realization", "number", "ensemble", "ens", "member_id")
MAX_AXIS = 2_000_000  # values along one dimension (GEBCO's 15" global grid has 86 400; hourly for a century 876 600)


def open_netcdf(path: Path, what: str):
    """Open lazily, times undecoded (HYCOM's `tau` and julian calendars break xarray's decoder)."""
    import xarray as xr

    path = Path(path)
    if not path.is_file():
        raise InputFileError(f"{path}: no such {what} file")
    try:
        ds = xr.open_dataset(path, engine="netcdf4", decode_times=False, mask_and_scale=True)
    except Exception as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputFileError(f"{path}: cannot read this {what} file as NetCDF ({first}); "
                             "check that the download is complete and is a NetCDF file") from None
    huge = {dim: size for dim, size in ds.sizes.items() if size > MAX_AXIS}
    if huge:  # from the header alone: reading its coordinates would take all the memory there is
        ds.close()
        dim, size = next(iter(huge.items()))
        raise InputFileError(f"{path}: declares {size:,} values along '{dim}', more than any {what} product has "
                             f"({MAX_AXIS:,} at most); the file is damaged or not what it says")
    return ds


def _units(var) -> str:
    return str(var.attrs.get("units", "")).strip().lower().replace("-", "_")


def _is_axis(name: str, var, standard: str, toward: str, other: str, names: tuple[str, ...]) -> bool:
    """By standard_name, then CF units (degrees_north/_east in their spellings), then the usual names."""
    units = _units(var)
    if var.attrs.get("standard_name") == standard or units in (f"degrees_{toward}", f"degree_{toward}",
                                                                f"degrees_{toward[0]}", f"degree_{toward[0]}"):
        return True
    return name.lower() in names and other not in units


def is_lat(name: str, var) -> bool:
    """A latitude, by standard_name, units or name."""
    return _is_axis(name, var, "latitude", "north", "east", LAT_NAMES)


def is_lon(name: str, var) -> bool:
    """A longitude, by standard_name, units or name."""
    return _is_axis(name, var, "longitude", "east", "north", LON_NAMES)


def index_dims(ds):
    """Give every dimension that lacks one an index from a 1-D variable along it (OSCAR v2's lat/lon)."""
    for dim in ds.dims:
        if dim in ds.coords:
            continue
        for name, var in ds.variables.items():
            if var.dims == (dim,) and name != dim and (is_lat(name, var) or is_lon(name, var)
                                                      or name.lower() in TIME_NAMES):
                ds = ds.assign_coords({dim: (dim, np.asarray(var.values), dict(var.attrs))})
                if name in ds.variables and name not in ds.dims:
                    ds = ds.drop_vars(name)
                break
    return ds


@dataclass(frozen=True)
class Axes:
    """The dimension names of a variable, by role."""

    lat: str
    lon: str
    time: str | None
    depth: str | None
    member: str | None = None  # an ensemble's members


def find_axes(ds, var_name: str, path: Path, horizontal: tuple[str, str] | None = None) -> Axes:
    """The latitude, longitude, time, depth and member dimensions of a variable, whatever a product calls them;
    `horizontal`: its row and column dims, on a curvilinear grid (taken as its lat and lon dims)."""
    var = ds[var_name]
    lat, lon = horizontal or (None, None)
    time = depth = member = None
    for dim in var.dims:
        if dim in (lat, lon):
            continue
        if member is None and dim.lower() in MEMBER_NAMES:
            member = dim
            continue
        coord = ds[dim] if dim in ds.variables else None
        if coord is None:
            continue
        units = _units(coord)
        if lat is None and is_lat(dim, coord):
            lat = dim
        elif lon is None and is_lon(dim, coord):
            lon = dim
        elif time is None and (" since " in units or dim.lower() in TIME_NAMES or coord.attrs.get("axis") == "T"):
            time = dim
        elif depth is None and (dim.lower() in DEPTH_NAMES or coord.attrs.get("positive") in ("down", "up")
                                or coord.attrs.get("axis") == "Z"):
            depth = dim
    if lat is None or lon is None:
        raise InputFileError(f"{path}: cannot tell latitude and longitude apart among the dims {var.dims} of "
                             f"'{var_name}'; the file needs lat/lon coordinates in degrees")
    for dim in var.dims:
        if dim not in (lat, lon, time, depth, member) and var.sizes[dim] != 1:
            raise InputFileError(f"{path}: '{var_name}' has an extra dimension '{dim}' of size {var.sizes[dim]} "
                                 "that glidermission does not know how to reduce")
    return Axes(lat=lat, lon=lon, time=time, depth=depth, member=member)


def find_variable(ds, standard_names: tuple[str, ...], names: tuple[str, ...]) -> str | None:
    """A data variable by CF standard_name first, then by the usual product names."""
    for standard in standard_names:
        for name, var in ds.data_vars.items():
            if var.attrs.get("standard_name") == standard and var.ndim >= 2:
                return name
    lowered = {name.lower(): name for name in ds.data_vars}
    for candidate in names:
        if candidate in lowered and ds[lowered[candidate]].ndim >= 2:
            return lowered[candidate]
    return None
