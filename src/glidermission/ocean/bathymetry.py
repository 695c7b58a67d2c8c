"""Bathymetry products (GEBCO, ETOPO 2022, ETOPO1, CF depth files): water depth, positive down."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputFileError
from .fields import GeoField
from .netcdf import find_axes, index_dims, open_netcdf
from .plausible import at_latlon, check_depth
from .select import Extent, find_window, read_window

# standard_name -> sign that turns the variable into depth positive down
STANDARD_SIGN = {
    "sea_floor_depth_below_geoid": 1.0,
    "sea_floor_depth_below_sea_surface": 1.0,
    "sea_floor_depth_below_mean_sea_level": 1.0,
    "sea_floor_depth": 1.0,
    "height_above_reference_ellipsoid": -1.0,
    "height_above_mean_sea_level": -1.0,
    "height_above_geoid": -1.0,
    "altitude": -1.0,
    "surface_altitude": -1.0,
}
NAME_SIGN = {"elevation": -1.0, "z": -1.0, "topo": -1.0, "height": -1.0, "depth": 1.0, "bathymetry": 1.0,
             "elev": -1.0, "band1": -1.0}
METRES = {"m", "meter", "meters", "metre", "metres", "m above sea level", ""}


def _find(ds, path: Path) -> tuple[str, float]:
    candidates = [(n, v) for n, v in ds.data_vars.items() if v.ndim == 2]
    for name, var in candidates:
        standard = var.attrs.get("standard_name")
        if standard in STANDARD_SIGN:
            return name, STANDARD_SIGN[standard]
    for name, _ in candidates:
        if name.lower() in NAME_SIGN:
            return name, NAME_SIGN[name.lower()]
    raise InputFileError(f"{path}: no bathymetry variable (looked for standard names like "
                         "sea_floor_depth_below_geoid / height_above_mean_sea_level and the names elevation, z, "
                         "depth); is this a bathymetry file?")


def read_bathymetry(path: Path, extent: Extent) -> GeoField:
    """Depth (m, positive down) over the extent only; NaN where the file has no value."""
    path = Path(path)
    with open_netcdf(path, "bathymetry") as ds:
        ds = index_dims(ds)
        name, sign = _find(ds, path)
        var = ds[name]
        positive = str(var.attrs.get("positive", "")).lower()
        if positive in ("up", "down"):
            sign = 1.0 if positive == "down" else -1.0
        units = str(var.attrs.get("units", "")).strip().lower()
        if units not in METRES:
            raise InputFileError(f"{path}: bathymetry '{name}' is in '{units}', not metres; convert the file first")
        axes = find_axes(ds, name, path)
        window = find_window(ds, axes.lat, axes.lon, extent, path, "bathymetry")
        data = read_window(var, axes.lat, axes.lon, window.lat_idx, window.lon_idx)
    check_depth(sign * data, at_latlon(window.lat, window.lon), str(path))
    return GeoField(lat=window.lat, lon=window.lon, values=(sign * data,))
