"""Bathymetry products (GEBCO, ETOPO 2022, ETOPO1, CF depth files): water depth, positive down."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputFileError
from .fields import GeoField
from .netcdf import find_axes, index_dims, open_netcdf
from .select import Extent, lat_indices, lon_indices, read_window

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
        lat_all = np.asarray(ds[axes.lat].values, dtype=float)
        lon_all = np.asarray(ds[axes.lon].values, dtype=float)
        lat_idx = lat_indices(lat_all, extent)
        lon_idx, lon = lon_indices(lon_all, extent)
        if lat_idx.size < 2 or lon_idx.size < 2:
            raise InputFileError(
                f"{path}: the box {extent.south:g}..{extent.north:g}°N, {extent.west:g}..{extent.east:g}°E is "
                f"outside the bathymetry ({lat_all.min():g}..{lat_all.max():g}°N)"
            )
        data = read_window(var, axes.lat, axes.lon, lat_idx, lon_idx)
    return GeoField(lat=lat_all[lat_idx], lon=lon, values=(sign * data,))
