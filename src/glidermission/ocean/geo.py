"""Longitudes in any convention and the one projection of a mission."""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from pyproj import CRS, Transformer

TOLERANCE_RAD = 1e-5  # a current of 1 m/s turned by at most 0.01 mm/s, a twentieth of a packed series' step
TOLERANCE_DEG = 1e-7  # a cell centre's latitude and longitude from a lattice: within about a centimetre
EXACT_POINTS = 1_000_000  # above this cell centres and their convergence come from a lattice, spread between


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


def lon_stretch(lat: float) -> float:
    """Degrees of longitude to a degree of latitude's length at latitude `lat` (held near the poles)."""
    return 1.0 / max(float(np.cos(np.radians(min(abs(lat), 89.0)))), 1e-3)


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


@functools.lru_cache(maxsize=16)
def _transforms(crs: str) -> tuple[CRS, Transformer, Transformer]:
    """The CRS and its two transformers, made once per process: every stage projects, and PROJ takes about 8 ms to
    make a transformer (pyproj's transformers are safe to share between threads)."""
    from pyproj import CRS, Transformer
    from pyproj.exceptions import CRSError

    from ..errors import OptionError

    try:
        parsed = CRS.from_user_input(crs)
    except CRSError as exc:
        raise OptionError(f"--crs '{crs}' is not a coordinate reference system PROJ understands ({exc})") from None
    if not parsed.is_projected or parsed.axis_info[0].unit_name not in ("metre", "meter"):
        raise OptionError(f"--crs '{crs}' must be a projected system in metres (e.g. an azimuthal equidistant)")
    return (parsed, Transformer.from_crs("EPSG:4326", parsed, always_xy=True),
            Transformer.from_crs(parsed, "EPSG:4326", always_xy=True))


class Projection:
    """Forward and inverse transforms between lon/lat and the mission's metric grid."""

    def __init__(self, crs: str):
        self.crs, self._fwd, self._inv = _transforms(crs)
        self.text = crs.strip() if crs.lstrip().startswith("+") else self.crs.to_string()

    def forward(self, lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._fwd.transform(lon, lat)

    def inverse(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._inv.transform(x, y)

    def inverse_grid(self, x: np.ndarray, y: np.ndarray, lon_base: float) -> tuple[np.ndarray, np.ndarray]:
        """lon, lat [y, x] at the points x × y (1-D, ascending), longitudes continuous from `lon_base`. Above
        EXACT_POINTS from a lattice every 16 points (halved down to 4, then every point) spread by bicubic splines,
        until within TOLERANCE_DEG of PROJ half-way between lattice points: PROJ takes about a second a million
        points, and a basin at 1 km is 23 M cells."""
        stride = 16
        while x.size * y.size > EXACT_POINTS and stride >= 4 and min(x.size, y.size) > 4 * stride:
            from scipy.interpolate import RectBivariateSpline

            rows, cols = _every(y.size, stride), _every(x.size, stride)
            lattice = self._inverse_at(x[cols], y[rows], lon_base)
            splines = [RectBivariateSpline(y[rows], x[cols], a, kx=3, ky=3, s=0) for a in lattice]
            worst = 0.0
            for r, c in _halfway(rows, cols, stride):
                yy, xx = y[r], x[c]
                exact = self._inverse_at(xx, yy, lon_base)
                worst = max(worst, _largest(np.maximum(*(np.abs(spline(yy, xx) - e)
                                                         for spline, e in zip(splines, exact)))))
            if worst <= TOLERANCE_DEG:
                return wrap_to(splines[0](y, x), lon_base), splines[1](y, x)
            stride //= 2
        return self._inverse_at(x, y, lon_base)

    def _inverse_at(self, x: np.ndarray, y: np.ndarray, lon_base: float) -> tuple[np.ndarray, np.ndarray]:
        lon, lat = self.inverse(*np.meshgrid(x, y))
        return wrap_to(lon, lon_base), np.asarray(lat, dtype=float)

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

    def convergence_grid(self, lon: np.ndarray, lat: np.ndarray, stride: int) -> tuple[np.ndarray, np.ndarray]:
        """`convergence` over a grid of points [row, col]: exact every `stride` rows and columns (and on the last)
        and linear between, the stride halved (down to 4, then every point) until the angle half-way between
        lattice points is within TOLERANCE_RAD of the exact one. It changes slowly across a grid, and PROJ takes
        about a second a million points."""
        ny, nx = lat.shape
        while stride >= 4 and min(ny, nx) > stride:  # at 2 or 1 the lattices would cost more than the exact
            rows, cols = _every(ny, stride), _every(nx, stride)
            c, s = self.convergence(lon[np.ix_(rows, cols)], lat[np.ix_(rows, cols)])
            worst = 0.0
            for mid in (np.ix_(r, c) for r, c in _halfway(rows, cols, stride)):
                cm, sm = self.convergence(lon[mid], lat[mid])  # half-way between: across, down and along the lines
                got_c, got_s = (_between(rows, cols, a, mid) for a in (c, s))
                worst = max(worst, np.abs(np.arctan2(got_s * cm - got_c * sm, got_c * cm + got_s * sm)).max())
            if worst <= TOLERANCE_RAD:
                return _spread(rows, cols, c, s, ny, nx)
            stride //= 2
        return self.convergence(lon, lat)

    def forward_lattice(self, lon: np.ndarray, lat: np.ndarray, stride: int) -> tuple[np.ndarray, np.ndarray, float]:
        """`forward` over the points lat × lon of a regular window (1-D axes; arrays [lat, lon]): exact every
        `stride` points along each axis (and at the last), bilinear between, with the largest error (m) found
        half-way between lattice points, across, down and along its lines, where a bilinear fit of a smooth map errs
        most. PROJ takes about a second a million points, and a basin holds 120 M of GEBCO's 15" samples."""
        rows, cols = _every(lat.size, stride), _every(lon.size, stride)
        lattice = self.forward(*np.meshgrid(lon[cols], lat[rows]))
        everywhere = np.ix_(np.arange(lat.size), np.arange(lon.size))
        x, y = (_between(rows, cols, np.asarray(a, dtype=float), everywhere) for a in lattice)
        worst = 0.0
        for r, c in _halfway(rows, cols, stride):
            if r.size and c.size:
                ex, ey = self.forward(*np.meshgrid(lon[c], lat[r]))
                worst = max(worst, _largest(np.hypot(x[np.ix_(r, c)] - ex, y[np.ix_(r, c)] - ey)))
        return x, y, worst


def _every(n: int, stride: int) -> np.ndarray:
    """Every `stride`-th of n points and the last: a lattice's lines."""
    return np.unique(np.r_[np.arange(0, n, stride), n - 1])


def _halfway(rows: np.ndarray, cols: np.ndarray, stride: int) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    """(rows, cols) of the points half-way between a lattice's lines (from _every): across its cells, down its
    lines and along them, where a fit between lattice points errs most."""
    half_rows, half_cols = np.arange(stride // 2, rows[-1] + 1, stride), np.arange(stride // 2, cols[-1] + 1, stride)
    return (half_rows, half_cols), (half_rows, cols), (rows, half_cols)


def _largest(off: np.ndarray) -> float:
    """The largest error of a fit, infinite where a point has none (outside the projection's domain)."""
    return float(off.max()) if np.isfinite(off).all() else np.inf


def _down(rows: np.ndarray, values: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Each column of values on the lattice's rows, linear at the rows `at`."""
    return np.stack([np.interp(at, rows, values[:, k]) for k in range(values.shape[1])], axis=1)


def _between(rows: np.ndarray, cols: np.ndarray, values: np.ndarray, at: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Values on the lattice rows × cols, linear in each direction, at the points at = np.ix_(r, c)."""
    return np.stack([np.interp(at[1][0, :], cols, row) for row in _down(rows, values, at[0][:, 0])], axis=0)


def _spread(rows: np.ndarray, cols: np.ndarray, c: np.ndarray, s: np.ndarray, ny: int, nx: int
            ) -> tuple[np.ndarray, np.ndarray]:
    """cos and sin on the lattice spread linearly onto every point, back on the unit circle, a row at a time (no
    temporaries the size of the grid)."""
    c_down, s_down = _down(rows, c, np.arange(ny)), _down(rows, s, np.arange(ny))
    out_c, out_s = np.empty((ny, nx)), np.empty((ny, nx))
    across = np.arange(nx)
    for r in range(ny):
        cr, sr = np.interp(across, cols, c_down[r]), np.interp(across, cols, s_down[r])
        norm = np.hypot(cr, sr)
        out_c[r], out_s[r] = cr / norm, sr / norm
    return out_c, out_s
