"""No-go zones on the grid: every cell any part of which a zone covers (or touches) is an obstacle for every planner
and the refinement, as the shallows are (GridMap.nogo), so that nothing kept to the other cells enters a zone, however
thin; a start, goal or via point inside one is refused, naming it and the nearest point outside."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import Infeasible, OptionError, PlanningError
from ..ocean.geo import Projection, lon_stretch
from ..ocean.gridmap import GridMap
from .zone_files import Zone

OUTSIDE_DEG = 1e-4  # how far past a zone's edge its nearest point outside is given (about 10 m)


def _near(geometry, lon_mid: float):
    """The zone in the grid's longitude convention (a zone drawn in 0..360 on a -180..180 grid, or back)."""
    from shapely import affinity

    shift = 360.0 * round((lon_mid - geometry.centroid.x) / 360.0)
    return affinity.translate(geometry, xoff=shift) if shift else geometry


def zone_mask(grid: GridMap, zone: Zone) -> np.ndarray:
    """The cells whose square meets the zone, its edge included (longitudes taken within 180° of the grid's middle,
    so that a grid across the antimeridian is one piece): those whose centre it holds, then of the others near it
    those whose square its outline crosses."""
    import shapely

    mid = float(grid.lon[grid.rows // 2, grid.cols // 2])
    geometry = _near(zone.geometry, mid)
    lon, lat = _within_180(grid.lon, mid), grid.lat
    box = _near_box(lon, lat, geometry.bounds, grid.cell_size_m)
    inside = np.zeros(grid.shape, dtype=bool)
    if not box.any():
        return inside
    shapely.prepare(geometry)
    inside[box] = shapely.intersects_xy(geometry, lon[box], lat[box])
    near = box & ~inside
    if min(grid.shape) > 1:  # else too few cells to be worth it
        grown = shapely.buffer(geometry, _reach(lon, lat, box))  # holds every centre whose square could meet it
        shapely.prepare(grown)
        near[near] = shapely.intersects_xy(grown, lon[near], lat[near])
    rows, cols = np.nonzero(near)
    if rows.size:
        inside[rows, cols] = shapely.intersects(geometry, shapely.polygons(_squares(grid, lon, mid, rows, cols)))
    return inside


def _within_180(lon: np.ndarray, mid: float) -> np.ndarray:
    far = np.abs(lon - mid) > 180.0  # only those are moved: the others keep their exact values
    return np.where(far, (lon - mid + 180.0) % 360.0 - 180.0 + mid, lon)


def _near_box(lon: np.ndarray, lat: np.ndarray, bounds: tuple[float, ...], cell_m: float) -> np.ndarray:
    """The cells whose centre lies within a cell of the zone's bounding box, in degrees where the box is."""
    west, south, east, north = bounds
    pad_lat = cell_m / 111_000.0
    pad_lon = pad_lat * lon_stretch(max(abs(south), abs(north)) + pad_lat)
    return (lon >= west - pad_lon) & (lon <= east + pad_lon) & (lat >= south - pad_lat) & (lat <= north + pad_lat)


def _reach(lon: np.ndarray, lat: np.ndarray, box: np.ndarray) -> float:
    """How far, in degrees, a square's corner can lie from its centre within the box's rows and columns: at most
    the longest step between neighbouring centres (a corner is half a step along each axis)."""
    rows, cols = np.nonzero(box)
    window = np.s_[max(rows.min() - 1, 0):rows.max() + 2, max(cols.min() - 1, 0):cols.max() + 2]
    a, b = lon[window], lat[window]
    steps = [np.hypot(np.diff(a, axis=k), np.diff(b, axis=k)) for k in (0, 1) if a.shape[k] > 1]
    return 1.01 * max((float(step.max()) for step in steps), default=0.0) + 1e-9


CORNERS = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]]) / 2.0


def _squares(grid: GridMap, lon: np.ndarray, mid: float, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """The closed rings (n, 5, 2) of the cells' squares in longitude/latitude (`lon`: the centres' within 180° of
    `mid`): their corners placed by PROJ from the grid's crs; on a grid without one, each corner the mean of the
    four centres around it (the grid's edge continued by a step as it runs)."""
    if grid.crs is not None:
        lon, lat = Projection(grid.crs).inverse(grid.x[cols][:, None] + CORNERS[:, 0] * grid.cell_size_m,
                                                grid.y[rows][:, None] + CORNERS[:, 1] * grid.cell_size_m)
        return np.stack([_within_180(np.asarray(lon), mid), np.asarray(lat)], axis=-1)
    ring = np.empty((rows.size, 5, 2))
    for k, (dx, dy) in enumerate((CORNERS + 0.5).astype(int)):
        for axis, values in enumerate((lon, grid.lat)):
            ring[:, k, axis] = sum(_centre(values, rows + dy - a, cols + dx - b) for a in (0, 1) for b in (0, 1)) / 4
    return ring


def _centre(values: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Cell centres' values at (rows, cols), continued linearly one cell past the grid's edges."""
    ny, nx = values.shape
    r, c = rows.clip(0, ny - 1), cols.clip(0, nx - 1)
    out = values[r, c]
    if ny > 1:
        out = out + np.abs(rows - r) * (values[r, c] - values[r + np.where(r == 0, 1, -1), c])
    if nx > 1:
        out = out + np.abs(cols - c) * (values[r, c] - values[r, c + np.where(c == 0, 1, -1)])
    return out


def zone_polygons(zone: Zone) -> list[list[np.ndarray]]:
    """Each polygon of the zone as its rings, outline first then holes: (n, 2) arrays of longitude, latitude."""
    parts = getattr(zone.geometry, "geoms", [zone.geometry])
    return [[np.asarray(p.exterior.coords)[:, :2]] + [np.asarray(r.coords)[:, :2] for r in p.interiors]
            for p in parts]


def _georeferenced(grid: GridMap) -> None:
    if grid.lat is None or grid.lon is None:
        raise OptionError("--avoid needs a grid with latitude and longitude (a crs): zones are drawn in longitude/"
                          "latitude; build the grid from a product, or with --crs")


def avoiding(grid: GridMap, zones: tuple[Zone, ...]) -> GridMap:
    """The grid with the zones' cells as obstacles (added to any it has already)."""
    if not zones:
        return grid
    _georeferenced(grid)
    nogo = np.zeros(grid.shape, dtype=bool) if grid.nogo is None else grid.nogo.copy()
    for zone in zones:
        nogo |= zone_mask(grid, zone)
    return replace(grid, nogo=nogo)


def zone_at(zones: tuple[Zone, ...], lat: float, lon: float) -> Zone | None:
    """The first zone holding the position (its edge included)."""
    from shapely.geometry import Point

    here = Point(lon, lat)
    for zone in zones:
        if _near(zone.geometry, lon).intersects(here):
            return zone
    return None


def nearest_outside(zone: Zone, lat: float, lon: float) -> tuple[float, float]:
    """The point just outside the zone nearest to a position inside it (lat, lon)."""
    from shapely.geometry import Point
    from shapely.ops import nearest_points

    geometry = _near(zone.geometry, lon)
    here = Point(lon, lat)
    edge = nearest_points(geometry.boundary, here)[0]
    dx, dy = edge.x - lon, edge.y - lat
    norm = float(np.hypot(dx, dy))
    for step in (OUTSIDE_DEG, 10 * OUTSIDE_DEG, 100 * OUTSIDE_DEG):
        if norm > 0:
            out = Point(edge.x + dx / norm * step, edge.y + dy / norm * step)
            if not geometry.intersects(out):
                return out.y, out.x
    return edge.y, edge.x


def check_outside(zones: tuple[Zone, ...], what: str, lat: float, lon: float) -> None:
    """Refuse a start, goal or via point inside a zone: which zone, and where outside it is nearest."""
    zone = zone_at(zones, lat, lon)
    if zone is None:
        return
    out_lat, out_lon = nearest_outside(zone, lat, lon)
    raise OptionError(f"{what} {lat:.5f},{lon:.5f} is inside the no-go zone '{zone.name}' ({zone.source}); the "
                      f"nearest point outside it is {out_lat:.5f},{out_lon:.5f}: move the {what} there, or leave "
                      "the zone out of --avoid")


def _joined(mask: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> bool:
    from scipy.ndimage import label

    labels, _ = label(mask)
    return bool(labels[a[1], a[0]] and labels[a[1], a[0]] == labels[b[1], b[0]])


def separating(grid: GridMap, zones: tuple[Zone, ...], a: tuple[int, int], b: tuple[int, int]) -> list[str]:
    """The zones that cut `a` off from `b` (each alone, else all together); none when the sea itself does."""
    if not zones or not _joined(grid.deep, a, b) or _joined(grid.glidable, a, b):
        return []
    alone = [z.name for z in zones if not _joined(grid.deep & ~zone_mask(grid, z), a, b)]
    return alone or [z.name for z in zones]


def explained(exc: PlanningError, grid: GridMap, zones: tuple[Zone, ...], a: tuple[int, int],
              b: tuple[int, int], what: str) -> PlanningError:
    """A failed stretch said of the zones where they are why: exit 1, naming them."""
    names = separating(grid, zones, a, b)
    if not names:
        return exc
    listed = ", ".join(f"'{n}'" for n in names)
    one = len(names) == 1
    return Infeasible(f"no path {what}: the no-go zone{'' if one else 's'} {listed} separate{'s' if one else ''} "
                      "them; choose points on the same side, or leave the zone out of --avoid")
