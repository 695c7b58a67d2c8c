"""Currents + bathymetry files + a box → GridMap: the one code path for `grid` and `plan`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputFileError
from .bathymetry import read_bathymetry
from .currents import read_currents
from .geo import Projection, aeqd_crs, normal_lon
from .gridmap import GridMap
from .regrid import grid_frame, regrid_currents, regrid_depth


@dataclass(frozen=True)
class Sources:
    """What to read and how: the files, the box, the cell size, the snapshot and the depth."""

    currents: Path
    bathymetry: Path
    bbox: tuple[float, float, float, float]
    cell_size_m: float = 1000.0
    time: str | None = None
    time_interp: str = "nearest"
    current_depth: str | None = None
    crs: str | None = None


def build_grid(src: Sources) -> GridMap:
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
    from ..errors import PlanningError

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
