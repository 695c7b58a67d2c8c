"""What plan.rrd and sim.rrd share: the sea as a reviewer reads it at a glance.

One frame for every 2-D and 3-D view (km east and north of the start; in 2-D north is up), the currents and land
as an image with arrows, the sea floor as one shaded mesh under a vertical exaggeration chosen from the box's
aspect, a geographic view framed on the route, and views that show the whole mission from the moment the file
opens (every plot over all of mission time, the time cursor at the end).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .colors import ramp
from .foxglove import subsample

ARROWS_ACROSS = 60
MESH_ACROSS = 200
NICE = (1, 2, 5, 10, 20, 50, 100, 200)
TIMELINES = ("mission_time", "cycle")
VEHICLE_COLOR = np.array([255, 255, 255], dtype=np.uint8)
@dataclass(frozen=True)
class SeriesColors:
    """The plots' colours: the same in both recordings, whatever the viewer would pick."""

    depth: tuple[int, int, int] = (40, 160, 90)
    miss: tuple[int, int, int] = (80, 200, 210)
    speed_over_ground: tuple[int, int, int] = (220, 90, 160)
    current: tuple[int, int, int] = (240, 160, 60)


SERIES_COLORS = SeriesColors()


def vertical_exaggeration(extent_km: float, deepest_m: float) -> float:
    """A round factor that makes the deepest water a quarter of the box's width: kilometres of depth under
    hundreds of kilometres of sea read as a floor, not as a wall."""
    want = 0.25 * extent_km / max(deepest_m / 1000.0, 1e-3)
    return float(min(NICE, key=lambda k: abs(math.log(k / max(want, 1e-9)))))


def map_zoom(lat: np.ndarray, lon: np.ndarray, pixels: float = 400.0) -> float:
    """The Web-Mercator zoom at which the route's extent (with a margin) fills about `pixels` of the view."""
    lat = np.clip(np.asarray(lat, dtype=float), -85.0, 85.0)
    lon = np.asarray(lon, dtype=float)

    def merc(phi):
        return np.log(np.tan(np.pi / 4 + np.radians(phi) / 2))

    span_x = max(float(np.ptp(lon)) / 360.0, 1e-9)
    span_y = max(float(np.ptp(merc(lat))) / (2 * np.pi), 1e-9)
    world = pixels / (1.3 * max(span_x, span_y))  # the whole world's width in pixels at the zoom wanted
    return float(np.clip(math.log2(world / 256.0), 1.0, 18.0))


@dataclass(frozen=True)
class Frame:
    """The recordings' shared frame: km east/north of the start, depth down scaled by `exaggeration` (chosen
    from `deepest_m`, the deepest water, which also sets where the 3-D view's floor lies)."""

    ox: float
    oy: float
    exaggeration: float
    deepest_m: float = 1000.0

    def plane(self, x_m, y_m) -> np.ndarray:
        """2-D view coordinates: km east, and km north drawn upward (the view's y grows down)."""
        return np.stack([(np.asarray(x_m) - self.ox) / 1000.0, -(np.asarray(y_m) - self.oy) / 1000.0], axis=-1)

    def world(self, x_m, y_m, depth_m) -> np.ndarray:
        return np.stack([(np.asarray(x_m) - self.ox) / 1000.0, (np.asarray(y_m) - self.oy) / 1000.0,
                         -np.asarray(depth_m) / 1000.0 * self.exaggeration], axis=-1)


def frame_for(x0: float, y0: float, cell: float, depth: np.ndarray, start: tuple[float, float]) -> Frame:
    """The recordings' frame: kilometres from the start, and how deep the deepest water is."""
    rows, cols = depth.shape
    extent_km = max(rows, cols) * cell / 1000.0
    deepest = float(np.nanmax(np.where(depth > 0, depth, np.nan))) if (depth > 0).any() else 1000.0
    return Frame(float(start[0]), float(start[1]), vertical_exaggeration(extent_km, deepest), deepest)


def log_sea(rec, path: str, frame: Frame, x0: float, y0: float, cell: float, u: np.ndarray, v: np.ndarray,
            depth: np.ndarray, top: float, static: bool = True) -> None:
    """Current speed as an image (land dark grey), arrows, in the 2-D frame; `top` is the colour scale's top."""
    import rerun as rr

    water = (depth > 0) & np.isfinite(u) & np.isfinite(v)
    rows, cols = depth.shape
    speed = np.where(water, np.hypot(np.nan_to_num(u), np.nan_to_num(v)), np.nan)
    corner = frame.plane(x0 - cell / 2, y0 + (rows - 0.5) * cell)[0:2]
    rec.log(f"{path}/speed", rr.Transform3D(translation=[corner[0], corner[1], 0.0],
                                            scale=[cell / 1000.0, cell / 1000.0, 1.0]), static=True)
    rec.log(f"{path}/speed", rr.Image(ramp(speed[::-1], 0.0, top)), static=static)
    ri, ci = subsample(depth.shape, ARROWS_ACROSS)
    cc, rr_ = np.meshgrid(ci, ri)
    keep = water[rr_, cc].ravel()
    step_km = max(1, int(np.ceil(max(depth.shape) / ARROWS_ACROSS))) * cell / 1000.0
    k = 0.8 * step_km / max(top, 1e-9)
    origins = frame.plane(x0 + cc.ravel() * cell, y0 + rr_.ravel() * cell)[keep]
    vectors = np.stack([u[rr_, cc].ravel(), -v[rr_, cc].ravel()], axis=-1)[keep] * k
    rec.log(f"{path}/arrows", rr.Arrows2D(origins=origins, vectors=np.nan_to_num(vectors), colors=[220, 230, 255]),
            static=static)


SHALLOW_RGBA = (255, 140, 0, 210)  # water too shallow to glide: an obstacle like land
FILLED_RGBA = (255, 255, 255, 90)  # currents assumed: filled into the product's coastal gap
NOGO_RGBA = (220, 30, 60, 150)  # a no-go zone's cells
NOGO_COLOR = (220, 30, 60)


def log_coast(rec, path: str, frame: Frame, x0: float, y0: float, cell: float, water: np.ndarray,
              glidable: np.ndarray, filled: np.ndarray | None, nogo: np.ndarray | None = None) -> None:
    """Over the current map: the water too shallow to glide, no-go zones, and the water whose currents were
    filled."""
    import rerun as rr

    rows = water.shape[0]
    rgba = np.zeros((*water.shape, 4), dtype=np.uint8)
    if filled is not None:
        rgba[filled & glidable] = FILLED_RGBA
    rgba[water & ~glidable] = SHALLOW_RGBA
    if nogo is not None:
        rgba[water & nogo] = NOGO_RGBA
    corner = frame.plane(x0 - cell / 2, y0 + (rows - 0.5) * cell)[0:2]
    rec.log(path, rr.Transform3D(translation=[corner[0], corner[1], 0.0], scale=[cell / 1000.0, cell / 1000.0, 1.0]),
            static=True)
    rec.log(path, rr.Image(rgba[::-1], color_model="RGBA", draw_order=5.0), static=True)


def log_zones(rec, frame: Frame, crs: str | None, zones: tuple, geo: bool) -> None:
    """Each zone's outline and holes, on the map and (with tiles) on the globe."""
    import rerun as rr

    from ..ocean.geo import Projection
    from ..plan.zones import zone_polygons

    rings = [(z.name, ring) for z in zones for polygon in zone_polygons(z) for ring in polygon]
    if not rings or crs is None:
        return
    projection = Projection(crs)
    strips = [frame.plane(*projection.forward(ring[:, 0], ring[:, 1])) for _, ring in rings]
    rec.log("/map/zones", rr.LineStrips2D(strips, colors=NOGO_COLOR, labels=[n for n, _ in rings],
                                          draw_order=6.0), static=True)
    if geo:
        rec.log("/geo/zones", rr.GeoLineStrings(lat_lon=[ring[:, ::-1] for _, ring in rings], colors=NOGO_COLOR,
                                                radii=rr.Radius.ui_points(2.0)), static=True)


def seafloor(frame: Frame, x0: float, y0: float, cell: float, depth: np.ndarray):
    """One mesh of the sea floor, vertex colours by depth and normals for shading; land sits at the surface."""
    import rerun as rr

    rows, cols = subsample(depth.shape, MESH_ACROSS)
    d = np.where(depth > 0, depth, 0.0)[np.ix_(rows, cols)]
    gx, gy = np.meshgrid(x0 + cols * cell, y0 + rows * cell)
    vertices = frame.world(gx.ravel(), gy.ravel(), d.ravel())
    ny, nx = d.shape
    idx = np.arange(ny * nx).reshape(ny, nx)
    a, b, c, e = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    triangles = np.concatenate([np.stack([a, b, e], 1), np.stack([a, e, c], 1)])
    z = vertices[:, 2].reshape(ny, nx)
    spacing = max(cols[1] - cols[0] if cols.size > 1 else 1, 1) * cell / 1000.0
    dzdy, dzdx = np.gradient(z, spacing) if min(ny, nx) > 1 else (np.zeros_like(z), np.zeros_like(z))
    normals = np.stack([-dzdx.ravel(), -dzdy.ravel(), np.ones(z.size)], axis=-1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    deepest = max(float(d.max()), 1.0)
    colors = ramp(deepest - d.ravel(), 0.0, deepest)
    colors[d.ravel() <= 0] = (110, 100, 80)  # land
    return rr.Mesh3D(vertex_positions=vertices, triangle_indices=triangles, vertex_normals=normals,
                     vertex_colors=colors)


def whole_mission():
    """Every timeline's whole range: plots and tracks show all of the mission wherever the cursor is."""
    import rerun as rr
    import rerun.blueprint as rrb

    return [rrb.VisibleTimeRange(t, start=rr.TimeRangeBoundary.infinite(), end=rr.TimeRangeBoundary.infinite())
            for t in TIMELINES]


def log_vehicle(rec, frame: Frame, indexes: list, x_m: np.ndarray, y_m: np.ndarray, z_m: np.ndarray) -> None:
    """The vehicle along the timelines, one position a sample: the views draw it at the cursor (their time
    range is the viewer's latest-at, while everything else in them is static), a few pixels wide at any zoom."""
    import rerun as rr

    n = len(x_m)
    rec.send_columns("/world/vehicle", indexes=indexes,
                     columns=rr.Points3D.columns(positions=frame.world(x_m, y_m, z_m),
                                                 radii=np.full(n, rr.Radius.ui_points(7.0)),
                                                 colors=np.tile(VEHICLE_COLOR, (n, 1))).partition(np.ones(n, int)))


def plot(origin: str, name: str):
    """A time-series view whose x axis spans the whole mission: the viewer's default is a window around the
    cursor, which on a week-long mission shows a few seconds."""
    import rerun as rr
    import rerun.blueprint as rrb

    everything = rr.TimeRange(start=rr.TimeRangeBoundary.infinite(), end=rr.TimeRangeBoundary.infinite())
    return rrb.TimeSeriesView(origin=origin, name=name, time_ranges=whole_mission(),
                              axis_x=rrb.TimeAxis(link="independent", view_range=everything))


def sea_view(frame: Frame, x_m: np.ndarray, y_m: np.ndarray):
    """The 3-D view looking north-east at the route from above its south-west, the grid on the deepest floor
    (at the surface it would be drawn over the whole sea)."""
    import rerun as rr
    import rerun.blueprint as rrb

    xy = frame.world(x_m, y_m, np.zeros(len(x_m)))[:, :2]
    low, high = xy.min(axis=0), xy.max(axis=0)
    span = max(float(np.max(high - low)), 1.0)
    floor = -frame.deepest_m / 1000.0 * frame.exaggeration
    centre = [*(0.5 * (low + high)).tolist(), 0.3 * floor]
    eye = [centre[0] - 0.45 * span, centre[1] - 0.75 * span, 0.55 * span + 0.2 * abs(floor)]
    return rrb.Spatial3DView(
        origin="/world", name=f"3-D (km; depth ×{frame.exaggeration:g})",
        line_grid=rrb.LineGrid3D(plane=rr.components.Plane3D((0.0, 0.0, 1.0), floor)),
        eye_controls=rrb.EyeControls3D(position=eye, look_target=centre, eye_up=[0.0, 0.0, 1.0]))


def panels():
    """The side panels folded away and the time panel down to its bar, so the views get the window; the bar on
    mission time with the cursor at the end (following), nothing playing from +0 s."""
    import rerun.blueprint as rrb

    return [rrb.BlueprintPanel(state="collapsed"), rrb.SelectionPanel(state="collapsed"),
            rrb.TimePanel(state="collapsed", timeline="mission_time", play_state="following")]


def cycles_at(times_s: np.ndarray, surfacing_s: np.ndarray) -> np.ndarray:
    """The glide cycle each time falls in: 0 from the start to the first surfacing, and so on."""
    return np.searchsorted(np.asarray(surfacing_s, dtype=float), np.asarray(times_s, dtype=float), side="right")
