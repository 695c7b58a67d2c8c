"""Start and goal onto glidable water: a deployment site on the beach or in a harbour's shallows is moved to the
nearest water one V fits in, when that is near enough."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import PlanningError
from .geo import Projection
from .gridmap import GridMap

SNAP_DISTANCE_M = 5000.0


@dataclass(frozen=True)
class Snap:
    """Where an asked-for start or goal is planned from: its cell, how far that cell's centre is from the position
    asked for, and why it was moved (None: the position's own cell is glidable)."""

    cell: tuple[int, int]
    distance_m: float
    moved_from: str | None = None  # "land", or "12.3 m of water"


GAP = "water without currents"
NOGO = "a no-go zone's cell"


def _what_is_at(grid: GridMap, cell: tuple[int, int]) -> str | None:
    x, y = cell
    if grid.glidable[y, x]:
        return None
    if grid.nogo is not None and grid.nogo[y, x] and grid.deep[y, x]:
        return NOGO
    if not grid.water[y, x]:
        return "land" if not (np.isfinite(grid.depth[y, x]) and grid.depth[y, x] > 0) else GAP
    return f"{grid.depth[y, x]:.1f} m of water"


def _phrase(found: str) -> str:
    if found == "land":
        return "on land"
    if found == NOGO:
        return f"in {NOGO} (the zone covers part of it)"
    if found == GAP:
        return f"in {GAP} (the product's coastal gap: --fill-currents nearest fills it)"
    return f"in {found}"


def _nearest(grid: GridMap, px: float, py: float) -> tuple[tuple[int, int], float] | None:
    ys, xs = np.nonzero(grid.glidable)
    if xs.size == 0:
        return None
    dist = np.hypot(grid.x[xs] - px, grid.y[ys] - py)
    best = int(np.argmin(dist))
    return (int(xs[best]), int(ys[best])), float(dist[best])


def _refuse(grid: GridMap, what: str, asked: str, found: str, nearest: tuple[tuple[int, int], float] | None,
            snap_m: float) -> PlanningError:
    deep = f" at least {grid.min_depth_m:g} m deep (bottom clearance + minimum dive)" if grid.min_depth_m > 0 else ""
    if nearest is None:
        return PlanningError(f"{what} {asked} is {_phrase(found)}, and no water of the grid is{deep or ' glidable'}; "
                             "plan in deeper water or lower --bottom-clearance / --min-dive-depth")
    cell, dist = nearest
    at = grid.cell_latlon(cell)
    where = f"{at[0]:.5f},{at[1]:.5f}" if at else f"cell {cell[0]},{cell[1]}"
    return PlanningError(f"{what} {asked} is {_phrase(found)}; the nearest water{deep} is {dist / 1000:.1f} km away "
                         f"at {where}, beyond --snap-distance {snap_m:g} m: move the {what} there or raise "
                         "--snap-distance")


def snap_position(grid: GridMap, lat: float, lon: float, what: str, snap_m: float = SNAP_DISTANCE_M) -> Snap:
    """The glidable cell nearest to a lat/lon, refused when it is more than `snap_m` away (or outside the grid)."""
    if grid.crs is None:
        raise PlanningError(f"the grid has no crs, so {what} cannot be given as lat/lon; use --{what}-cell X,Y")
    projection = Projection(grid.crs)
    px, py = projection.forward(np.array([lon]), np.array([lat]))
    px, py = float(px[0]), float(py[0])
    half = grid.cell_size_m / 2
    if not (grid.x[0] - half <= px <= grid.x[-1] + half and grid.y[0] - half <= py <= grid.y[-1] + half):
        xs = np.array([grid.x[0], grid.x[-1], grid.x[0], grid.x[-1]])
        ys = np.array([grid.y[0], grid.y[0], grid.y[-1], grid.y[-1]])
        lats, lons = projection.latlon(xs, ys)
        raise PlanningError(f"{what} {lat:.5f},{lon:.5f} is outside the grid, which spans latitude "
                            f"{lats.min():.3f}..{lats.max():.3f} and longitude {lons.min():.3f}..{lons.max():.3f}; "
                            f"move the {what} inside it, or build the grid on a box that holds it (--bbox)")
    own = (int(np.clip(round((px - grid.x[0]) / grid.cell_size_m), 0, grid.cols - 1)),
           int(np.clip(round((py - grid.y[0]) / grid.cell_size_m), 0, grid.rows - 1)))
    found = _what_is_at(grid, own)
    if found is None:
        return Snap(cell=own, distance_m=float(np.hypot(grid.x[own[0]] - px, grid.y[own[1]] - py)))
    nearest = _nearest(grid, px, py)
    if nearest is None or nearest[1] > snap_m:
        raise _refuse(grid, what, f"{lat:.5f},{lon:.5f}", found, nearest, snap_m)
    return Snap(cell=nearest[0], distance_m=nearest[1], moved_from=found)


def snap_cell(grid: GridMap, cell: tuple[int, int], what: str) -> Snap:
    """A cell as given: a cell is exact, so one that is not glidable is refused, naming the nearest that is."""
    x, y = cell
    if not (0 <= x < grid.cols and 0 <= y < grid.rows):
        raise PlanningError(f"{what} cell {x},{y} is outside the grid (columns 0..{grid.cols - 1}, rows "
                            f"0..{grid.rows - 1})")
    found = _what_is_at(grid, cell)
    if found is None:
        return Snap(cell=cell, distance_m=0.0)
    nearest = _nearest(grid, float(grid.x[x]), float(grid.y[y]))
    near = "" if nearest is None else (f"; the nearest glidable cell is {nearest[0][0]},{nearest[0][1]}, "
                                       f"{nearest[1] / 1000:.1f} km away")
    raise PlanningError(f"{what} cell {x},{y} is {_phrase(found)}, not water one glide cycle fits in (at least "
                        f"{grid.min_depth_m:g} m deep){near}; choose a glidable cell")
