"""Current products (OSCAR v1/v2, Copernicus, HYCOM, any CF file): east/north velocity in m/s."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from ..errors import InputFileError, OptionError
from ..timing import iso_of, parse_time
from .curvilinear import Curvilinear, curved_window, find_curvilinear, regularised
from .fields import GeoField
from .netcdf import Axes, find_axes, find_variable, index_dims, open_netcdf
from .plausible import at_latlon, check_currents
from .select import DepthPick, Extent, find_window, parse_depth, pick_depth, pick_time, read_window
from .sigma import Formula, column_weights, formula_of, level_depths, terrain_following

EAST_STANDARD = ("eastward_sea_water_velocity", "surface_eastward_sea_water_velocity", "sea_water_x_velocity",
                 "eastward_sea_water_velocity_assuming_no_tide")
NORTH_STANDARD = ("northward_sea_water_velocity", "surface_northward_sea_water_velocity", "sea_water_y_velocity",
                  "northward_sea_water_velocity_assuming_no_tide")
EAST_NAMES = ("u", "uo", "water_u", "ucur", "u_velocity", "uvel")
NORTH_NAMES = ("v", "vo", "water_v", "vcur", "v_velocity", "vvel")

M_PER_S = {"m/s", "ms-1", "ms^-1", "m.s-1", "m*s-1", "meter/sec", "meters/sec", "meter/second", "meters/second",
           "metre/second", "metres/second", "metre/sec", "metres/sec", "msec-1", "meter second-1",
           "meters second-1", "metre second-1", "metres second-1", "mps", "m/sec"}
CM_PER_S = {"cm/s", "cms-1", "cms^-1", "cm.s-1", "centimeter/sec", "centimeters/second", "centimetre/second",
            "centimeters/sec", "cm/sec"}


def unit_factor(units: str, name: str, path: Path) -> float:
    """Multiplier that turns the variable's units into m/s; refuses what it does not know."""
    key = " ".join(str(units).strip().lower().split())
    compact = key.replace(" ", "")
    if key in M_PER_S or compact in M_PER_S:
        return 1.0
    if key in CM_PER_S or compact in CM_PER_S:
        return 0.01
    shown = units if units else "no units attribute"
    raise InputFileError(f"{path}: velocity '{name}' is in '{shown}', not m/s or cm/s; "
                         "convert the file or set its units attribute (e.g. units = \"m s-1\")")


def _named(ds, names: tuple[str, str], path: Path) -> tuple[str, str]:
    """The velocity variables the user named (--currents-var U,V)."""
    for name in names:
        if name not in ds.data_vars:
            found = ", ".join(n for n, v in ds.data_vars.items() if v.ndim >= 2) or "none"
            raise InputFileError(f"{path}: no variable '{name}' (--currents-var); the file's gridded variables: "
                                 f"{found}")
    return names[0], names[1]


def read_currents(path: Path, extent: Extent, time: str | None = None, time_interp: str = "nearest",
                  current_depth: str | None = None, member: int | None = None,
                  names: tuple[str, str] | None = None) -> GeoField:
    """Read u, v over the extent only: one time (or a blend of two), one depth (or a depth average), one member
    of an ensemble; `names` = (eastward, northward) when the file's names and attributes do not say."""
    path = Path(path)
    with open_netcdf(path, "currents") as ds:
        ds = index_dims(ds)
        if names is not None:
            east, north = _named(ds, names, path)
        else:
            east = find_variable(ds, EAST_STANDARD, EAST_NAMES)
            north = find_variable(ds, NORTH_STANDARD, NORTH_NAMES)
        if east is None or north is None:
            missing = "eastward" if east is None else "northward"
            raise InputFileError(f"{path}: no {missing} velocity variable (looked for standard_name "
                                 f"{(EAST_STANDARD if east is None else NORTH_STANDARD)[0]} and the names "
                                 f"{', '.join(EAST_NAMES if east is None else NORTH_NAMES)}); is this a currents "
                                 "file? If it is, name its variables with --currents-var U,V")
        axes, curved = _axes(ds, east, path)
        if curved is None:
            window = find_window(ds, axes.lat, axes.lon, extent, path, "currents")
            where = at_latlon(window.lat, window.lon)
        else:
            window = curved_window(ds, east, north, curved, extent, names is not None, path)
            where = window.where()
        picks = []
        tpick = None
        if axes.member is not None and ds[east].sizes[axes.member] > 1:
            n = ds[east].sizes[axes.member]
            if member is None:
                raise InputFileError(f"{path}: an ensemble of {n} members ('{axes.member}'); plan it with "
                                     "'glidermission ensemble'")
            if not 0 <= member < n:
                raise InputFileError(f"{path}: no member {member}; the ensemble has members 0..{n - 1}")
            picks.append((axes.member, (member,), (1.0,)))
        if axes.time is not None:
            tpick = pick_time(ds[axes.time], time, time_interp, path)
            picks.append((axes.time, tpick.indices, tpick.weights))
        if axes.depth is None and current_depth is not None:
            raise OptionError(f"{path}: this product has no depth levels (a surface field); leave out --current-depth")
        column = None  # terrain-following levels: the depth is another level in every column
        if axes.depth is not None and current_depth is not None and terrain_following(ds[axes.depth]):
            column = formula_of(ds, ds[axes.depth], path)
        elif axes.depth is not None:
            dpick = _levels(ds[axes.depth], current_depth, path)
            picks.append((axes.depth, dpick.indices, dpick.weights))

        def pair(chosen: list) -> list[np.ndarray]:
            """East and north, m/s, at the window's points, of the chosen member, time and levels."""
            out = []
            for name in (east, north):
                var = ds[name]
                factor = unit_factor(var.attrs.get("units", ""), name, path)
                if curved is None:
                    out.append(_reduce(var, axes.lat, axes.lon, window.lat_idx, window.lon_idx, chosen) * factor)
                else:
                    out.append(_reduce(var, *var.dims[-2:], *window.indices(name == east), chosen) * factor)
            return out if curved is None else window.east_north(*out)

        if column is None:
            out = pair(picks)
        else:
            points = (window.lat_idx, window.lon_idx) if curved is None else \
                (np.arange(window.rows.start, window.rows.stop), np.arange(window.cols.start, window.cols.stop))
            out = _at_depth(ds, column, pair, picks, axes.depth, points, current_depth, path)
        units = str(ds[east].attrs.get("units", ""))
    check_currents(out[0], out[1], where, str(path), units)
    if not np.isfinite(out[0]).any():
        raise InputFileError(f"{path}: every current in the box is missing (NaN/fill); the box may be on land")
    if curved is None:
        lat, lon = window.lat, window.lon
    else:
        lat, lon, out = regularised(window.grid, window.rows, window.cols, out, extent)
    return GeoField(lat=lat, lon=lon, values=tuple(out), time=tpick.iso if tpick else None)


def _axes(ds, east: str, path: Path) -> tuple[Axes, Curvilinear | None]:
    """The velocity's dims by role, and its 2-D coordinates when it lies on a curvilinear grid."""
    curved = find_curvilinear(ds, east)
    return find_axes(ds, east, path, None if curved is None else (curved.ydim, curved.xdim)), curved


def _levels(coord, current_depth: str | None, path: Path) -> DepthPick:
    """The level(s) of --current-depth; the surface (the top level) of terrain-following levels."""
    if not terrain_following(coord):
        return pick_depth(coord.values, current_depth, path)
    values = np.asarray(coord.values, dtype=float)
    top = int(np.argmax(values)) if str(coord.attrs.get("positive", "up")).lower() == "up" else int(np.argmin(values))
    return DepthPick((top,), (1.0,))


def _at_depth(ds, formula: Formula, pair, picks: list, level_dim: str, points: tuple[np.ndarray, np.ndarray],
              request: str, path: Path) -> list[np.ndarray]:
    """Each column's current at --current-depth on terrain-following levels, with the levels' depths in that
    column (its sea floor, and its free surface at the picked time); `pair(picks)` reads the velocities. The levels
    are read one at a time, and only those some column weighs: a window of 50 levels is not held whole."""
    seabed_var = ds[formula.depth]
    seabed = read_window(seabed_var, *seabed_var.dims[-2:], *points)
    eta = np.zeros_like(seabed)
    if formula.eta is not None:
        var = ds[formula.eta]
        eta = np.nan_to_num(_reduce(var, *var.dims[-2:], *points, [p for p in picks if p[0] in var.dims]))
    target, mean = parse_depth(request)
    if not np.isfinite(seabed).any():
        raise InputFileError(f"{path}: its sea floor '{formula.depth}' has no value in the box, so the depths of its "
                             "terrain-following levels are unknown; leave out --current-depth (the surface is read)")
    deepest = float(np.nanmax(seabed))
    if not mean and target > deepest:
        raise OptionError(f"--current-depth {target:g} m is below the sea floor of every column of {path.name} in "
                          f"the box (at most {deepest:.0f} m, its '{formula.depth}'); give a shallower depth, or "
                          f"mean:{target:g} to average down to the sea floor")
    weights = column_weights(level_depths(formula, seabed, eta), seabed, target, mean)
    total = norm = None
    for k in np.flatnonzero(weights.reshape(len(weights), -1).max(axis=1) > 0):
        values = np.stack(pair([*picks, (level_dim, (int(k),), (1.0,))]))
        ok = np.isfinite(values)
        part, share = np.where(ok, values * weights[k], 0.0), np.where(ok, weights[k], 0.0)
        total, norm = (part, share) if total is None else (total + part, norm + share)
    with np.errstate(invalid="ignore", divide="ignore"):
        return list(np.where(norm > 0, total / norm, np.nan))


def _reduce(var, lat_dim: str, lon_dim: str, lat_idx: np.ndarray, lon_idx: np.ndarray,
            picks: list[tuple[str, tuple[int, ...], tuple[float, ...]]]) -> np.ndarray:
    """Blend the picked members/times/levels (NaN-aware, so a level under the seabed does not poison the mean)."""
    for dim, indices, _ in picks:
        var = var.isel({dim: list(indices)})
    extra = [d for d in var.dims if d not in (lat_dim, lon_dim) and d not in [p[0] for p in picks]]
    var = var.isel({d: 0 for d in extra})
    var = var.transpose(*[p[0] for p in picks], lat_dim, lon_dim)
    data = read_window(var, lat_dim, lon_dim, lat_idx, lon_idx)
    for _, _, weights in picks:
        w = np.asarray(weights).reshape((-1,) + (1,) * (data.ndim - 1))
        ok = np.isfinite(data)
        total = np.where(ok, data * w, 0.0).sum(axis=0)
        norm = np.where(ok, w, 0.0).sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            data = np.where(norm > 0, total / norm, np.nan)
    return data


def member_count(path: Path) -> int:
    """How many members an ensemble product holds (1: not an ensemble)."""
    with open_netcdf(Path(path), "currents") as ds:
        ds = index_dims(ds)
        east = find_variable(ds, EAST_STANDARD, EAST_NAMES)
        if east is None:
            return 1
        axes, _ = _axes(ds, east, Path(path))
        return 1 if axes.member is None else int(ds[east].sizes[axes.member])


def snapshot_times(path: Path) -> list[str]:
    """The times (UTC ISO 8601) of every snapshot in a currents file, in file order; [] when it has no time."""
    import cftime

    from ..timing import iso_of

    path = Path(path)
    with open_netcdf(path, "currents") as ds:
        ds = index_dims(ds)
        east = find_variable(ds, EAST_STANDARD, EAST_NAMES)
        if east is None:
            return []
        axes, _ = _axes(ds, east, path)
        if axes.time is None:
            return []
        coord = ds[axes.time]
        dates = cftime.num2date(np.asarray(coord.values, dtype=float), str(coord.attrs.get("units", "")),
                                str(coord.attrs.get("calendar", "standard")))
        return [iso_of(d) for d in np.atleast_1d(dates)]


def expand(pattern: Path) -> list[Path]:
    """The currents files of a path or a glob pattern (one file per day, as OSCAR ships them), sorted."""
    text = str(pattern)
    if not any(c in text for c in "*?["):
        return [Path(pattern)]
    import glob

    found = sorted(Path(p) for p in glob.glob(text))
    if not found:
        raise InputFileError(f"{pattern}: no file matches this pattern; check the folder and the wildcard")
    return found


def snapshot_index(pattern: Path) -> list[tuple[str, Path]]:
    """(time, file) of every snapshot in the files of a path or pattern, in time order."""
    files = expand(pattern)
    found = [(t, f) for f in files for t in snapshot_times(f)]
    if len(files) > 1 and len(found) < len(files):
        bad = next(f for f in files if not snapshot_times(f))
        raise InputFileError(f"{bad}: a currents file without a time axis among several; each file must say its time")
    return sorted(found, key=lambda tf: tf[0])


def currents_at(source: Path, extent: Extent, time: str | None, time_interp: str = "nearest",
                current_depth: str | None = None, member: int | None = None,
                names: tuple[str, str] | None = None) -> GeoField:
    """The currents at --time (the first snapshot when none is given), nearest or linear, from one file or from a
    pattern of files exactly alike: a pattern's snapshots are its files', and a time outside them is refused."""
    files = expand(source)
    requested = time.partition("/")[0] or None if time else None
    if len(files) == 1:
        return read_currents(files[0], extent, requested, time_interp, current_depth, member,
                             names)
    index = snapshot_index(source)

    def read(k: int) -> GeoField:
        return read_currents(index[k][1], extent, index[k][0], "nearest", current_depth, member,
                             names)

    if requested is None:
        return read(0)
    target = parse_time(requested)
    seconds = np.array([(parse_time(t) - target).total_seconds() for t, _ in index])
    step = float(np.median(np.diff(seconds))) if len(seconds) > 1 else 86400.0
    if not seconds[0] - step / 2 <= 0.0 <= seconds[-1] + step / 2:
        raise OptionError(f"--time {requested} is outside {source}, whose files cover {index[0][0]} to "
                          f"{index[-1][0]}; choose a time inside them or other files")
    if time_interp != "linear":
        return read(int(np.argmin(np.abs(seconds))))
    after = int(np.clip(np.searchsorted(seconds, 0.0), 1, len(seconds) - 1))
    w = float(np.clip(-seconds[after - 1] / (seconds[after] - seconds[after - 1]), 0.0, 1.0))
    a, b = read(after - 1), read(after)
    return replace(a, values=tuple((1 - w) * x + w * y for x, y in zip(a.values, b.values)), time=iso_of(target))
