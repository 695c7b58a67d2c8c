"""Currents + bathymetry files + a box → GridMap: the one code path for `grid` and `plan`."""

from __future__ import annotations

from dataclasses import replace
from datetime import timedelta
from pathlib import Path

import numpy as np

from ..errors import InputFileError, OptionError
from ..timing import iso_of, parse_time
from .bathymetry import open_bathymetry
from .cache import cached_build
from .coastal import CoastalFill, fill_gap, original_share
from .currents import currents_at, expand, read_currents, snapshot_index
from .fields import GeoField
from .geo import Projection, aeqd_crs, normal_lon
from .gridfile import is_grid_file, read_grid
from .gridmap import GridMap, check_size
from .regrid import GridFrame, grid_frame, regrid_currents, regrid_depth, regrid_filled
from .scratch import Scratch
from .select import Extent
from .series import CurrentSeries, pack
from .spec import EnvironmentSpec


def check_sources(src: EnvironmentSpec) -> None:
    """Real data needs both files and a box; say which is missing."""
    missing = [name for name in ("currents", "bathymetry", "bbox") if getattr(src, name) is None]
    if missing:
        raise OptionError(f"no --{missing[0]} given; real data needs --currents, --bathymetry and --bbox "
                          "(or pass --grid FILE)")
    coastal_fill(src).check()
    if src.bathymetry_positive not in (None, "up", "down"):
        raise OptionError(f"--bathymetry-positive must be up or down; got '{src.bathymetry_positive}'")
    if src.time_interp not in ("nearest", "linear"):
        raise OptionError(f"--time-interp must be nearest or linear; got '{src.time_interp}'")
    if not src.cell_size_m > 0:
        raise OptionError(f"--cell-size must be a positive number of metres; got {src.cell_size_m}")


def coastal_fill(src: EnvironmentSpec) -> CoastalFill:
    """How an environment spec asks for the coastal gap to be filled."""
    return CoastalFill(src.fill_currents, src.fill_distance_m)


def onto_cells(frame: GridFrame, currents: GeoField, fill: CoastalFill) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A product's currents on the cells, its coastal gap filled first on its own grid: u, v and the cells whose
    currents were filled."""
    filled = fill_gap(currents, fill)
    u, v = regrid_currents(frame, filled)
    if filled is currents:
        return u, v, np.zeros(u.shape, dtype=bool)
    return u, v, regrid_filled(frame, original_share(currents, filled))


def window(text: str | None) -> tuple[str | None, str | None]:
    """--time START/END of a time-varying read (either end may be empty)."""
    if text is None:
        return None, None
    start, _, end = text.partition("/")
    for value in (start, end):
        if value:
            parse_time(value)
    return start or None, end or None


def _snapshots(pattern: Path, span: tuple[str | None, str | None]) -> list[tuple[str, Path]]:
    """The snapshots (time, file) from the last at or before START to the first at or after END."""
    index = snapshot_index(pattern)
    if not index:
        return []
    start, end = (None if t is None else parse_time(t) for t in span)
    dates = [parse_time(t) for t, _ in index]
    if start is not None and dates[-1] < start:
        raise OptionError(f"--time {span[0]} is after the last snapshot of {pattern} ({index[-1][0]}); "
                          "choose a window the currents cover")
    first = 0 if start is None else max((i for i in range(len(index)) if dates[i] <= start), default=0)
    last = len(index) - 1 if end is None else min((i for i in range(len(index)) if dates[i] >= end),
                                                  default=len(index) - 1)
    return index[first:last + 1]


def _series(src: EnvironmentSpec, frame: GridFrame, member: int | None) -> tuple[CurrentSeries, np.ndarray] | None:
    """Every snapshot in the window, read and regridded one at a time into packed arrays, and the cells filled in
    any of them (None: one snapshot)."""
    snaps = _snapshots(src.currents, window(src.time))
    if len(snaps) <= 1:
        return None
    return _read_series(snaps, frame, src.current_depth, coastal_fill(src), member, src.currents_var, src.max_memory)


def _read_series(snaps: list[tuple[str, Path]], frame: GridFrame, current_depth: str | None, fill: CoastalFill,
                 member: int | None = None, names: tuple[str, str] | None = None, budget: int | None = None
                 ) -> tuple[CurrentSeries, np.ndarray]:
    ny, nx = frame.lat.shape
    check_size(nx, ny, len(snaps), budget=budget)
    times = [t for t, _ in snaps]
    t0 = parse_time(times[0])
    seconds = np.array([(parse_time(t) - t0).total_seconds() for t in times])
    store = Scratch((len(snaps), ny, nx))
    series = CurrentSeries(t0=times[0], times_s=seconds, u=store.u, v=store.v, store=store)
    filled = np.zeros((ny, nx), dtype=bool)
    for i, (when, path) in enumerate(snaps):  # one snapshot in floats at a time
        currents = read_currents(path, frame.extent, when, "nearest", current_depth, member, names)
        east, north, gap = onto_cells(frame, currents, fill)
        store.u[i], store.v[i] = pack(east, f"{path}: u"), pack(north, f"{path}: v")
        series.release(i + 1)
        filled |= gap
    return series, filled


def build_grid(src: EnvironmentSpec, member: int | None = None) -> GridMap:
    """Read the box of both products (one `member` of an ensemble) and bring them onto one metric grid."""
    check_sources(src)
    projection = Projection(src.crs or aeqd_crs(src.bbox))
    frame = grid_frame(src.bbox, src.cell_size_m, projection, src.max_memory)
    read = _series(src, frame, member) if src.time_varying else None
    series = None
    if read is not None:
        series, filled = read
        (u, v), when = series.snapshot(0), series.t0
    else:
        currents = currents_at(src.currents, frame.extent, src.time, src.time_interp, src.current_depth, member,
                               src.currents_var)
        u, v, filled = onto_cells(frame, currents, coastal_fill(src))
        when = currents.time
    bathymetry = open_bathymetry(src.bathymetry, frame.extent, src.bathymetry_var, src.bathymetry_positive)
    depth = regrid_depth(frame, bathymetry)
    lon = normal_lon(frame.lon)
    grid = GridMap(x=frame.x, y=frame.y, u=u, v=v, depth=depth, cell_size_m=float(src.cell_size_m),
                   lat=frame.lat, lon=lon, crs=projection.text, time=when, series=series,
                   filled=filled & (depth > 0), fill=src.fill_currents)
    if not grid.water.any():
        raise InputFileError(f"every cell of the box {src.bbox} is land or has no current in {Path(src.currents).name} "
                             f"and {src.bathymetry.name}; move the box over open water")
    return grid


def at_time(grid: GridMap, spec: EnvironmentSpec) -> GridMap:
    """A grid-map file's snapshots as asked: all of them in the window when time-varying, else the one at `time`
    (the first when none is given)."""
    series = grid.series
    if series is None:
        return grid  # one snapshot: static, time-varying or not
    t0 = parse_time(series.t0)
    if not spec.time_varying:
        offset = 0.0 if spec.time is None else (parse_time(spec.time) - t0).total_seconds()
        i = int(np.argmin(np.abs(series.times_s - offset)))
        when = iso_of(t0 + timedelta(seconds=float(series.times_s[i])))
        u, v = series.snapshot(i)
        return replace(grid, u=u, v=v, time=when, series=None)
    start, end = window(spec.time)
    a = 0.0 if start is None else (parse_time(start) - t0).total_seconds()
    b = np.inf if end is None else (parse_time(end) - t0).total_seconds()
    times = series.times_s
    lo = int(np.searchsorted(times, a, side="right")) - 1
    hi = int(np.searchsorted(times, b, side="left"))
    keep = slice(max(lo, 0), min(hi + 1, len(times)))
    if keep.stop - keep.start == len(times):
        return grid  # the whole series: the grid as read (and so still its file, ocean/origin.py)
    shift = float(times[keep][0])
    new_t0 = iso_of(t0 + timedelta(seconds=shift))
    kept = replace(series.window(keep), t0=new_t0, times_s=times[keep] - shift)
    u, v = kept.snapshot(0)
    return replace(grid, u=u, v=v, time=new_t0, series=kept)


def load_environment(spec: EnvironmentSpec, speed_mps: float, min_depth_m: float) -> GridMap:
    """The GridMap a mission plans in (a grid file or real data), rescaled to the requested current mode, glidable
    where the water is at least `min_depth_m` deep."""
    if spec.grid is not None:
        grid = at_time(read_grid(spec.grid, budget=spec.max_memory), spec)
    elif spec.currents is None and spec.bathymetry is None:
        raise OptionError("no environment given; pass --grid FILE, or --currents, --bathymetry and --bbox, "
                          "or a mission file")
    else:
        check_sources(spec)
        files = [*expand(Path(spec.currents)), Path(spec.bathymetry)]
        grid = cached_build(spec, files, lambda: build_grid(spec))
        check_size(grid.cols, grid.rows, 1 if grid.series is None else len(grid.series), budget=spec.max_memory)
    if spec.current_ratio is not None:
        grid = grid.with_current_ratio(spec.current_ratio, speed_mps)
    return grid.glidable_for(min_depth_m)


def frame_of(grid: GridMap) -> GridFrame:
    """The cells of an existing georeferenced grid, so that other products are read onto exactly them."""
    if grid.crs is None:
        raise OptionError("the grid has no crs, so a product file cannot be read onto it; give a grid-map file "
                          "of the same shape instead")
    projection = Projection(grid.crs)
    centre, _ = projection.inverse(grid.x[grid.cols // 2], grid.y[grid.rows // 2])
    base = float(centre) - 180.0
    lon, lat = projection.inverse_grid(grid.x, grid.y, base)
    extent = Extent(south=float(lat.min()), north=float(lat.max()), west=float(lon.min()), east=float(lon.max()),
                    lon_base=base)
    return GridFrame(x=grid.x, y=grid.y, lat=lat, lon=lon, cell=grid.cell_size_m, extent=extent,
                     projection=projection)


def _fill_of(grid: GridMap) -> CoastalFill:
    """Another product read onto a grid has its coastal gap filled the way the grid's was (default: nearest)."""
    return CoastalFill(grid.fill if grid.fill in ("nearest", "zero", "none") else "nearest")


def currents_onto(grid: GridMap, path: Path, time: str | None = None, time_interp: str = "nearest",
                  current_depth: str | None = None) -> GridMap:
    """The grid with its currents replaced by another product's, read onto the same cells."""
    frame = frame_of(grid)
    currents = currents_at(path, frame.extent, time, time_interp, current_depth)  # a file, or a pattern of them
    u, v, filled = onto_cells(frame, currents, _fill_of(grid))
    return replace(grid, u=u, v=v, time=currents.time, filled=filled & (grid.depth > 0))


def bathymetry_onto(grid: GridMap, path: Path) -> GridMap:
    """The grid with its seabed replaced by another product's, read onto the same cells."""
    frame = frame_of(grid)
    return replace(grid, depth=regrid_depth(frame, open_bathymetry(path, frame.extent)))


def forecast_onto(grid: GridMap, path: Path) -> GridMap:
    """A forecast on the grid's cells with all its snapshots: a currents product (or pattern of files) read onto
    them, or a grid-map file of the same cells; the grid's seabed stays."""
    path = Path(path)
    if is_grid_file(path):
        other = read_grid(path)
        if other.shape != grid.shape or abs(other.cell_size_m - grid.cell_size_m) > 1e-6:
            raise InputFileError(f"{path}: a {other.cols}x{other.rows} grid of {other.cell_size_m:g} m, but the plan's "
                                 f"is {grid.cols}x{grid.rows} of {grid.cell_size_m:g} m; give a forecast of the plan's "
                                 "cells or a product file")
        origin = (float(other.x[0]), float(other.y[0])), (float(grid.x[0]), float(grid.y[0]))
        if other.crs != grid.crs or max(abs(a - b) for a, b in zip(*origin)) > 1e-3 * grid.cell_size_m:
            raise InputFileError(f"{path}: the same size of grid, but of another sea (projection {other.crs}, first "
                                 f"cell at {origin[0][0]:.0f},{origin[0][1]:.0f} m; the plan's {grid.crs}, "
                                 f"{origin[1][0]:.0f},{origin[1][1]:.0f} m); give a forecast of the plan's cells or a "
                                 "product file")
        return replace(grid, u=other.u, v=other.v, time=other.time, series=other.series)
    snaps = snapshot_index(path)
    if len(snaps) <= 1:
        return currents_onto(grid, path)
    series, filled = _read_series(snaps, frame_of(grid), None, _fill_of(grid))
    u, v = series.snapshot(0)
    return replace(grid, u=u, v=v, time=series.t0, series=series, filled=filled & (grid.depth > 0))


def issue_time(path: Path) -> str:
    """When a forecast was issued: its forecast_reference_time (or time_coverage_start) attribute, else its first
    time step (UTC ISO 8601)."""
    import netCDF4

    files = expand(Path(path))
    for name in ("forecast_reference_time", "time_coverage_start"):
        try:
            with netCDF4.Dataset(files[0]) as ds:
                value = getattr(ds, name, None)
        except OSError:
            raise InputFileError(f"{files[0]}: cannot read this forecast as NetCDF; check the file") from None
        if value is not None:
            return iso_of(parse_time(str(value)))
    if is_grid_file(files[0]):
        grid = read_grid(files[0])
        if grid.time is None:
            raise InputFileError(f"{files[0]}: no forecast_reference_time attribute and no time: when was this "
                                 "forecast issued? add the attribute")
        return grid.time
    snaps = snapshot_index(Path(path))
    if not snaps:
        raise InputFileError(f"{path}: no forecast_reference_time attribute and no time axis: when was this forecast "
                             "issued? add the attribute")
    return snaps[0][0]


def write_grid_file(src: EnvironmentSpec, out: Path) -> GridMap:
    """`grid`: the environment on its metric grid, written as a grid-map file (refused before any work when `out`
    cannot be written)."""
    from ..files import check_file
    from .gridfile import write_grid

    check_file(out)
    grid = build_grid(src)
    write_grid(grid, out)
    return grid
