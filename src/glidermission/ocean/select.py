"""Choosing what to read: the box, the time and the depth, as index lists for lazy xarray selection."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import timedelta

import numpy as np

from ..errors import InputFileError, OptionError
from ..timing import iso_of, parse_time
from .geo import wrap_to


@dataclass(frozen=True)
class Extent:
    """A lat/lon window with longitudes continuous from `lon_base` (east may exceed 180)."""

    south: float
    north: float
    west: float
    east: float
    lon_base: float


def _bracket(sorted_values: np.ndarray, low: float, high: float) -> slice:
    """Indices covering [low, high] plus one sample beyond each end, for interpolation."""
    i0 = max(int(np.searchsorted(sorted_values, low, side="right")) - 1, 0)
    i1 = min(int(np.searchsorted(sorted_values, high, side="left")) + 1, sorted_values.size)
    return slice(i0, i1)


def lat_indices(lat: np.ndarray, extent: Extent) -> np.ndarray:
    """Indices into the file's latitude (ascending or descending) covering the extent, south first."""
    order = np.argsort(lat, kind="stable")
    return order[_bracket(lat[order], extent.south, extent.north)]


def lon_indices(lon: np.ndarray, extent: Extent) -> tuple[np.ndarray, np.ndarray]:
    """Indices into the file's longitude covering the extent, west first, and their continuous values.

    Any convention works (−180..180, 0..360, OSCAR's 20..420): longitudes are wrapped to start at
    the extent's base, and repeated seam columns (OSCAR v1 ≥ 380, ETOPO1's doubled ±180) are dropped.
    """
    wrapped = wrap_to(lon, extent.lon_base)
    _, first = np.unique(np.round(wrapped, 6), return_index=True)
    order = first[np.argsort(wrapped[first], kind="stable")]
    keep = order[_bracket(wrapped[order], extent.west, extent.east)]
    return keep, wrapped[keep]


@dataclass(frozen=True)
class Window:
    """Where the extent lies in a file: indices along its lat and lon dims and the coordinates they give."""

    lat_idx: np.ndarray
    lon_idx: np.ndarray
    lat: np.ndarray
    lon: np.ndarray


def find_window(ds, lat_dim: str, lon_dim: str, extent: Extent, path, what: str) -> Window:
    """The samples covering the extent; refuse a box that the file does not cover."""
    lat_all = np.asarray(ds[lat_dim].values, dtype=float)
    lon_all = np.asarray(ds[lon_dim].values, dtype=float)
    lat_idx = lat_indices(lat_all, extent)
    lon_idx, lon = lon_indices(lon_all, extent)
    if lat_idx.size < 2 or lon_idx.size < 2:
        raise InputFileError(
            f"{path}: the box {extent.south:g}..{extent.north:g}°N, {extent.west:g}..{extent.east:g}°E is outside "
            f"the {what} ({lat_all.min():g}..{lat_all.max():g}°N, {lon_all.min():g}..{lon_all.max():g}°E); "
            "move --bbox or use a file that covers it"
        )
    return Window(lat_idx=lat_idx, lon_idx=lon_idx, lat=lat_all[lat_idx], lon=lon)


def read_window(var, lat_dim: str, lon_dim: str, lat_idx: np.ndarray, lon_idx: np.ndarray):
    """Load only the window: sorted indices for the file, then reordered in memory."""
    lat_sorted = np.sort(lat_idx)
    lon_sorted = np.sort(lon_idx)
    window = var.isel({lat_dim: lat_sorted, lon_dim: lon_sorted})
    data = np.asarray(window.transpose(..., lat_dim, lon_dim).values, dtype=np.float64)
    lat_pos = np.searchsorted(lat_sorted, lat_idx)
    lon_pos = np.searchsorted(lon_sorted, lon_idx)
    return data[..., lat_pos, :][..., lon_pos]


@dataclass(frozen=True)
class TimePick:
    """Which snapshots to blend: indices with weights, and the time they stand for (ISO 8601 UTC)."""

    indices: tuple[int, ...]
    weights: tuple[float, ...]
    iso: str


def pick_time(coord, requested: str | None, interp: str, path) -> TimePick:
    """Nearest snapshot, or the linear blend of the two around the requested time."""
    import cftime

    values = np.asarray(coord.values, dtype=float)
    units = str(coord.attrs.get("units", ""))
    calendar = str(coord.attrs.get("calendar", "standard"))
    if " since " not in units:
        raise InputFileError(f"{path}: time coordinate has units '{units}', expected '<unit> since <date>'")
    dates = cftime.num2date(values, units, calendar)
    if requested is None:
        return TimePick((0,), (1.0,), iso_of(dates[0]))
    target = parse_time(requested)
    wanted = float(cftime.date2num(cftime.datetime(*target.timetuple()[:6], calendar=calendar), units, calendar))
    step = float(np.median(np.diff(values))) if values.size > 1 else float(cftime.date2num(
        cftime.num2date(values[0], units, calendar) + timedelta(days=1), units, calendar) - values[0])
    if not (values.min() - step / 2 <= wanted <= values.max() + step / 2):
        raise OptionError(f"--time {requested} is outside {path.name}, which covers {iso_of(dates[0])} to "
                          f"{iso_of(dates[-1])}; choose a time inside it or another file")
    order = np.argsort(values)
    if interp == "linear" and values.size > 1:
        pos = int(np.clip(np.searchsorted(values[order], wanted), 1, values.size - 1))
        i0, i1 = int(order[pos - 1]), int(order[pos])
        w1 = float(np.clip((wanted - values[i0]) / (values[i1] - values[i0]), 0.0, 1.0))
        return TimePick((i0, i1), (1.0 - w1, w1), iso_of(target))
    nearest = int(np.argmin(np.abs(values - wanted)))
    return TimePick((nearest,), (1.0,), iso_of(dates[nearest]))


@dataclass(frozen=True)
class DepthPick:
    """Level indices and weights that turn a profile into one value (a level, or a depth average)."""

    indices: tuple[int, ...]
    weights: tuple[float, ...]


def parse_depth(request: str) -> tuple[float, bool]:
    """--current-depth M or mean:M: (M, whether it is a depth average)."""
    text = request.strip().lower()
    mean = text.startswith("mean:")
    try:
        target = float(text[5:] if mean else text)
    except ValueError:
        raise OptionError(f"--current-depth '{request}' must be a depth in metres (M) or mean:M") from None
    if not target >= 0:
        raise OptionError(f"--current-depth '{request}' must be zero or more metres")
    return target, mean


def pick_depth(levels: np.ndarray, request: str | None, path) -> DepthPick:
    """--current-depth M: interpolate to M; mean:M: trapezoidal average from the surface to M."""
    levels = np.abs(np.asarray(levels, dtype=float))
    order = np.argsort(levels)
    if request is None:
        return DepthPick((int(order[0]),), (1.0,))
    target, mean = parse_depth(request)
    sorted_levels = levels[order]
    if target > sorted_levels[-1]:
        raise OptionError(f"--current-depth {target:g} m is below the deepest level of {path.name} "
                          f"({sorted_levels[-1]:g} m)")
    if not mean or target <= sorted_levels[0]:
        pos = int(np.searchsorted(sorted_levels, target))
        if pos == 0 or sorted_levels[pos] == target:
            return DepthPick((int(order[pos]),), (1.0,))
        d0, d1 = sorted_levels[pos - 1], sorted_levels[pos]
        w1 = (target - d0) / (d1 - d0)
        return DepthPick((int(order[pos - 1]), int(order[pos])), (1.0 - w1, w1))
    # Piecewise-linear profile, constant above the first level, integrated from 0 to target.
    knots = np.concatenate([[0.0], sorted_levels[sorted_levels < target], [target]])
    weights = np.zeros(levels.size)
    for a, b in zip(knots[:-1], knots[1:]):
        for depth_at, share in ((a, 0.5), (b, 0.5)):
            pos = int(np.searchsorted(sorted_levels, depth_at))
            if pos == 0:
                weights[order[0]] += share * (b - a)
            else:
                d0, d1 = sorted_levels[pos - 1], sorted_levels[min(pos, levels.size - 1)]
                w1 = 0.0 if d1 == d0 else (depth_at - d0) / (d1 - d0)
                weights[order[pos - 1]] += share * (b - a) * (1 - w1)
                weights[order[min(pos, levels.size - 1)]] += share * (b - a) * w1
    used = np.flatnonzero(weights > 0)
    return DepthPick(tuple(int(i) for i in used), tuple(float(w) for w in weights[used] / target))
