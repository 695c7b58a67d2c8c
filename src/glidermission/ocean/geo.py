"""Longitudes in any convention and the one projection of a mission."""

from __future__ import annotations

import numpy as np


def box_span(west: float, east: float) -> tuple[float, float]:
    """West and east of a box as a continuous range (east > west), whatever the convention."""
    west = float(west)
    east = float(east)
    while east <= west:
        east += 360.0
    return west, east


def wrap_to(lon: np.ndarray, west: float) -> np.ndarray:
    """Longitudes moved into [west, west + 360), so a box crossing the antimeridian stays continuous."""
    return (np.asarray(lon, dtype=float) - west) % 360.0 + west


def normal_lon(lon: np.ndarray) -> np.ndarray:
    """Longitudes in −180..180, the convention of every output."""
    return (np.asarray(lon, dtype=float) + 180.0) % 360.0 - 180.0


def box_centre(bbox: tuple[float, float, float, float]) -> tuple[float, float]:
    """The middle of a box in any longitude convention, for the default projection."""
    w, s, e, n = bbox
    w, e = box_span(w, e)
    return (s + n) / 2.0, float(normal_lon((w + e) / 2.0))


def aeqd_at(lat: float, lon: float) -> str:
    """Azimuthal equidistant centred on a point: true distances from it, small distortion nearby."""
    return f"+proj=aeqd +lat_0={lat:.6f} +lon_0={lon:.6f} +x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs"


def aeqd_crs(bbox: tuple[float, float, float, float]) -> str:
    """The default projection of a mission: azimuthal equidistant centred on its box."""
    return aeqd_at(*box_centre(bbox))


class Projection:
    """Forward and inverse transforms between lon/lat and the mission's metric grid."""

    def __init__(self, crs: str):
        from pyproj import CRS, Transformer
        from pyproj.exceptions import CRSError

        from ..errors import OptionError

        try:
            self.crs = CRS.from_user_input(crs)
        except CRSError as exc:
            raise OptionError(f"--crs '{crs}' is not a coordinate reference system PROJ understands ({exc})") from None
        if not self.crs.is_projected or self.crs.axis_info[0].unit_name not in ("metre", "meter"):
            raise OptionError(f"--crs '{crs}' must be a projected system in metres (e.g. an azimuthal equidistant)")
        self.text = crs.strip() if crs.lstrip().startswith("+") else self.crs.to_string()
        self._fwd = Transformer.from_crs("EPSG:4326", self.crs, always_xy=True)
        self._inv = Transformer.from_crs(self.crs, "EPSG:4326", always_xy=True)

    def forward(self, lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._fwd.transform(lon, lat)

    def inverse(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._inv.transform(x, y)

    def latlon(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Grid metres to (lat, lon) arrays, longitudes in −180..180."""
        lon, lat = self.inverse(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        return np.asarray(lat, dtype=float), normal_lon(lon)

    def rotate_to_grid(self, lon: np.ndarray, lat: np.ndarray, east: np.ndarray,
                       north: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Geographic east/north vector components into the grid's x/y axes at each point.

        A rotation by the meridian convergence, the angle between true north and grid north, which
        is measured by projecting a short step (about 10 m) north; magnitudes are kept.
        """
        c, s = self.convergence(lon, lat)
        return east * c - north * s, east * s + north * c

    def convergence(self, lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """cos and sin of the angle from true north to grid north at each point."""
        x0, y0 = self.forward(lon, lat)
        xn, yn = self.forward(lon, np.asarray(lat) + 1e-4)
        gamma = np.arctan2(-(np.asarray(xn) - x0), np.asarray(yn) - y0)
        return np.cos(gamma), np.sin(gamma)
