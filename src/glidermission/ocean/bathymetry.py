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


# words of a long_name that say the values are heights (NOAA's ETOPO5: "Relief Of the Surface of the Earth")
HEIGHT_WORDS = ("relief", "elevation", "topography", "height")


def _sign_of(name: str, var) -> float | None:
    """+1 for depths, -1 for heights, from the CF attributes, the usual names or the long name; None: unknown."""
    positive = str(var.attrs.get("positive", "")).lower()
    if positive in ("up", "down"):
        return 1.0 if positive == "down" else -1.0
    standard = var.attrs.get("standard_name")
    if standard in STANDARD_SIGN:
        return STANDARD_SIGN[standard]
    if name.lower() in NAME_SIGN:
        return NAME_SIGN[name.lower()]
    long_name = str(var.attrs.get("long_name", "")).lower()
    if any(word in long_name for word in HEIGHT_WORDS):
        return -1.0
    return None


def _find(ds, path: Path, name: str | None, positive: str | None) -> tuple[str, float]:
    """The bathymetry variable and its sign: as named (--bathymetry-var, --bathymetry-positive), else found."""
    grids = {n: v for n, v in ds.data_vars.items() if v.ndim == 2}
    if name is not None and name not in grids:
        raise InputFileError(f"{path}: no 2-D variable '{name}' (--bathymetry-var); its 2-D variables: "
                             f"{', '.join(grids) or 'none'}")
    if name is None:
        known = [n for n, v in grids.items() if v.attrs.get("standard_name") in STANDARD_SIGN]
        known += [n for n in grids if n.lower() in NAME_SIGN and n not in known]
        if not known and len(grids) == 1:
            known = list(grids)
        if not known:
            raise InputFileError(f"{path}: no bathymetry variable (looked for standard names like "
                                 "sea_floor_depth_below_geoid / height_above_mean_sea_level and the names elevation, "
                                 f"z, depth among {', '.join(grids) or 'no 2-D variables'}); name it with "
                                 "--bathymetry-var NAME (and --bathymetry-positive up|down)")
        name = known[0]
    if positive is not None:
        return name, 1.0 if positive == "down" else -1.0
    sign = _sign_of(name, grids[name])
    if sign is None:
        raise InputFileError(f"{path}: '{name}' does not say which way it points (no positive, standard_name or "
                             "telling name); give --bathymetry-positive up (heights, negative under the sea) or down "
                             "(depths)")
    return name, sign


def read_bathymetry(path: Path, extent: Extent, name: str | None = None, positive: str | None = None) -> GeoField:
    """Depth (m, positive down) over the extent only; NaN where the file has no value. `name` and `positive`
    ("up" or "down") when the file's names and attributes do not say."""
    path = Path(path)
    with open_netcdf(path, "bathymetry") as ds:
        ds = index_dims(ds)
        name, sign = _find(ds, path, name, positive)
        var = ds[name]
        units = str(var.attrs.get("units", "")).strip().lower()
        if units not in METRES:
            raise InputFileError(f"{path}: bathymetry '{name}' is in '{units}', not metres; convert the file first")
        axes = find_axes(ds, name, path)
        window = find_window(ds, axes.lat, axes.lon, extent, path, "bathymetry")
        data = read_window(var, axes.lat, axes.lon, window.lat_idx, window.lon_idx)
    check_depth(sign * data, at_latlon(window.lat, window.lon), str(path))
    return GeoField(lat=window.lat, lon=window.lon, values=(sign * data,))
