"""Currents + bathymetry files + a box → GridMap: the one code path for `grid` and `plan`."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from ..errors import InputFileError, OptionError, PlanningError
from .bathymetry import read_bathymetry
from .currents import read_currents
from .geo import Projection, aeqd_crs, normal_lon
from .gridfile import read_grid
from .gridmap import GridMap
from .regrid import GridFrame, grid_frame, regrid_currents, regrid_depth
from .select import Extent
from .spec import EnvironmentSpec


def check_sources(src: EnvironmentSpec) -> None:
    """Real data needs both files and a box; say which is missing."""
    missing = [name for name in ("currents", "bathymetry", "bbox") if getattr(src, name) is None]
    if missing:
        raise OptionError(f"no --{missing[0]} given; real data needs --currents, --bathymetry and --bbox "
                          "(or pass --grid FILE)")
    if src.time_interp not in ("nearest", "linear"):
        raise OptionError(f"--time-interp must be nearest or linear; got '{src.time_interp}'")
    if not src.cell_size_m > 0:
        raise OptionError(f"--cell-size must be a positive number of metres; got {src.cell_size_m}")


def build_grid(src: EnvironmentSpec) -> GridMap:
    """Read the box of both products and bring them onto one metric grid."""
    check_sources(src)
    projection = Projection(src.crs or aeqd_crs(src.bbox))
    frame = grid_frame(src.bbox, src.cell_size_m, projection)
    currents = read_currents(src.currents, frame.extent, src.time, src.time_interp, src.current_depth)
    bathymetry = read_bathymetry(src.bathymetry, frame.extent)
    u, v = regrid_currents(frame, currents)
    depth = regrid_depth(frame, bathymetry)
    lon = normal_lon(frame.lon)
    grid = GridMap(x=frame.x, y=frame.y, u=u, v=v, depth=depth, cell_size_m=float(src.cell_size_m),
                   lat=frame.lat, lon=lon, crs=projection.text, time=currents.time)
    if not grid.water.any():
        raise InputFileError(f"every cell of the box {src.bbox} is land or has no current in {src.currents.name} "
                             f"and {src.bathymetry.name}; move the box over open water")
    return grid


def nearest_water_cell(grid: GridMap, lat: float, lon: float, what: str) -> tuple[int, int]:
    """Snap a position to the nearest water cell; refuse when that is more than one cell away."""
    if grid.crs is None:
        raise PlanningError(f"the grid has no crs, so {what} cannot be given as lat/lon; use --{what}-cell X,Y")
    px, py = Projection(grid.crs).forward(np.array([lon]), np.array([lat]))
    px, py = float(px[0]), float(py[0])
    half = grid.cell_size_m / 2
    if not (grid.x[0] - half <= px <= grid.x[-1] + half and grid.y[0] - half <= py <= grid.y[-1] + half):
        raise PlanningError(f"{what} {lat:.5f},{lon:.5f} is outside the grid; widen --bbox or move the {what}")
    ys, xs = np.nonzero(grid.water)
    dist = np.hypot(grid.x[xs] - px, grid.y[ys] - py)
    best = int(np.argmin(dist))
    if dist[best] > np.sqrt(2) * grid.cell_size_m:
        raise PlanningError(f"{what} {lat:.5f},{lon:.5f} is on land: the nearest water cell is "
                            f"{dist[best] / 1000:.1f} km away; move the {what} into open water")
    return int(xs[best]), int(ys[best])


def load_environment(spec: EnvironmentSpec, speed_mps: float) -> GridMap:
    """The GridMap a mission plans in (a grid file or real data), rescaled to the requested current mode."""
    if spec.grid is not None:
        grid = read_grid(spec.grid)
    elif spec.currents is None and spec.bathymetry is None:
        raise OptionError("no environment given; pass --grid FILE, or --currents, --bathymetry and --bbox, "
                          "or a mission file")
    else:
        grid = build_grid(spec)
    if spec.current_ratio is not None:
        grid = grid.with_current_ratio(spec.current_ratio, speed_mps)
    return grid


def frame_of(grid: GridMap) -> GridFrame:
    """The cells of an existing georeferenced grid, so that other products are read onto exactly them."""
    if grid.crs is None:
        raise OptionError("the grid has no crs, so a product file cannot be read onto it; give a grid-map file "
                          "of the same shape instead")
    projection = Projection(grid.crs)
    lon, lat = projection.inverse(*np.meshgrid(grid.x, grid.y))
    lat = np.asarray(lat, dtype=float)
    lon = np.asarray(lon, dtype=float)
    centre = float(lon[grid.rows // 2, grid.cols // 2])
    base = centre - 180.0
    lon = (lon - base) % 360.0 + base
    extent = Extent(south=float(lat.min()), north=float(lat.max()), west=float(lon.min()), east=float(lon.max()),
                    lon_base=base)
    return GridFrame(x=grid.x, y=grid.y, lat=lat, lon=lon, cell=grid.cell_size_m, extent=extent,
                     projection=projection)


def currents_onto(grid: GridMap, path: Path, time: str | None = None, time_interp: str = "nearest",
                  current_depth: str | None = None) -> GridMap:
    """The grid with its currents replaced by another product's, read onto the same cells."""
    frame = frame_of(grid)
    currents = read_currents(path, frame.extent, time, time_interp, current_depth)
    u, v = regrid_currents(frame, currents)
    return replace(grid, u=u, v=v, time=currents.time)


def bathymetry_onto(grid: GridMap, path: Path) -> GridMap:
    """The grid with its seabed replaced by another product's, read onto the same cells."""
    frame = frame_of(grid)
    return replace(grid, depth=regrid_depth(frame, read_bathymetry(path, frame.extent)))
