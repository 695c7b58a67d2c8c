"""Bathymetry products (GEBCO, ETOPO 2022, ETOPO1, CF depth files): water depth, positive down."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputFileError
from .netcdf import find_axes, index_dims, open_netcdf
from .plausible import at_latlon, check_depth
from .select import Extent, Window, find_window, read_window

BLOCK_SAMPLES = 1 << 21  # samples read at a time (16 MB as floats), whatever the file's resolution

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


@dataclass(frozen=True)
class Bathymetry:
    """Depth (m, positive down) over a box of a bathymetry file, read a block of rows at a time: a basin's GEBCO
    15" samples (120 M, 1 GB as floats) are never held whole."""

    path: Path
    name: str
    sign: float
    lat_dim: str
    lon_dim: str
    window: Window

    @property
    def lat(self) -> np.ndarray:
        """The window's latitudes, ascending."""
        return self.window.lat

    @property
    def lon(self) -> np.ndarray:
        """The window's longitudes, continuous and ascending."""
        return self.window.lon

    def blocks(self, overlap: int = 0, spanning: np.ndarray | None = None) -> Iterator[tuple[int, np.ndarray]]:
        """(first row, depths [rows, lon]) from south to north, NaN where the file has no value, each checked for
        implausible depths as it is read; consecutive blocks share `overlap` rows. With `spanning` (latitudes) only
        the blocks whose rows span one of them are read."""
        n = self.lat.size
        step = max(2, BLOCK_SAMPLES // self.lon.size)
        wanted = None if spanning is None else self._rows_at(np.ravel(spanning))
        with open_netcdf(self.path, "bathymetry") as ds:
            var = index_dims(ds)[self.name]
            for first in range(0, n, step):
                last = min(first + step + overlap, n)
                if wanted is None or wanted[first:last].any():
                    data = self.sign * read_window(var, self.lat_dim, self.lon_dim, self.window.lat_idx[first:last],
                                                   self.window.lon_idx)
                    check_depth(data, at_latlon(self.lat[first:last], self.lon), str(self.path))
                    yield first, data
                if last == n:
                    return

    def _rows_at(self, lat: np.ndarray) -> np.ndarray:
        """Each window row (and one past the last): whether a latitude lies above the row before it, up to its own
        (so a block of rows spans it); a million at a time, as a basin's cells are tens of millions."""
        rows = np.zeros(self.lat.size + 1, dtype=bool)
        for a in range(0, lat.size, 1 << 20):
            rows[np.searchsorted(self.lat, lat[a:a + (1 << 20)])] = True
        return rows


def open_bathymetry(path: Path, extent: Extent, name: str | None = None, positive: str | None = None) -> Bathymetry:
    """The bathymetry over the extent, its variable, units and coverage checked before any of it is read. `name`
    and `positive` ("up" or "down") when the file's names and attributes do not say."""
    path = Path(path)
    with open_netcdf(path, "bathymetry") as ds:
        ds = index_dims(ds)
        name, sign = _find(ds, path, name, positive)
        units = str(ds[name].attrs.get("units", "")).strip().lower()
        if units not in METRES:
            raise InputFileError(f"{path}: bathymetry '{name}' is in '{units}', not metres; convert the file first")
        axes = find_axes(ds, name, path)
        window = find_window(ds, axes.lat, axes.lon, extent, path, "bathymetry")
    return Bathymetry(path=path, name=name, sign=sign, lat_dim=axes.lat, lon_dim=axes.lon, window=window)
