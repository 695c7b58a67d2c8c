"""Builders of Foxglove well-known messages (as plain dicts for JSON encoding)."""

from __future__ import annotations

import base64
import math
from typing import Any

import numpy as np

from .mcap_log import stamp

FLOAT32 = 7
ENU_FRAME = "plan_enu"


def identity_pose(x: float = 0.0, y: float = 0.0, z: float = 0.0, yaw: float = 0.0) -> dict[str, Any]:
    """A foxglove pose at an offset, unrotated."""
    return {"position": {"x": x, "y": y, "z": z},
            "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)}}


def enu_transform(ns: int) -> dict[str, Any]:
    """foxglove.FrameTransform placing the plan's local ENU frame (metres from the start) in the world."""
    pose = identity_pose()
    return {"timestamp": stamp(ns), "parent_frame_id": "world", "child_frame_id": ENU_FRAME,
            "translation": pose["position"], "rotation": pose["orientation"]}


def color(r: float, g: float, b: float, a: float = 1.0) -> dict[str, float]:
    """A foxglove colour."""
    return {"r": r, "g": g, "b": b, "a": a}


def entity(ns: int, ident: str, **primitives: list) -> dict[str, Any]:
    """A foxglove scene entity of the given primitives."""
    kinds = ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models")
    return {"timestamp": stamp(ns), "frame_id": ENU_FRAME, "id": ident, "lifetime": {"sec": 0, "nsec": 0},
            "frame_locked": False, "metadata": [], **{k: primitives.get(k, []) for k in kinds}}


def line_strip(x: np.ndarray, y: np.ndarray, z: np.ndarray, rgba: dict[str, float],
               thickness: float = 2.0) -> dict[str, Any]:
    """A foxglove line strip through the points."""
    points = [{"x": float(a), "y": float(b), "z": float(c)} for a, b, c in zip(x, y, z)]
    return {"type": 0, "pose": identity_pose(), "thickness": thickness, "scale_invariant": True, "points": points,
            "color": rgba, "colors": [], "indices": []}


def spheres(x: np.ndarray, y: np.ndarray, z: np.ndarray, size: float, rgba: dict[str, float]) -> list[dict]:
    """foxglove spheres of one size and colour at the points."""
    return [{"pose": identity_pose(float(a), float(b), float(c)), "size": {"x": size, "y": size, "z": size},
             "color": rgba} for a, b, c in zip(x, y, z)]


def arrows(x: np.ndarray, y: np.ndarray, u: np.ndarray, v: np.ndarray, scale: float,
           rgba: dict[str, float]) -> list[dict]:
    """foxglove arrows from the points along the vectors, scaled for the map."""
    out = []
    for a, b, du, dv in zip(x, y, u, v):
        speed = math.hypot(du, dv)
        if not math.isfinite(speed) or speed == 0:
            continue
        length = speed * scale
        out.append({"pose": identity_pose(float(a), float(b), 0.0, math.atan2(dv, du)), "shaft_length": 0.75 * length,
                    "shaft_diameter": 0.05 * length, "head_length": 0.25 * length, "head_diameter": 0.12 * length,
                    "color": rgba})
    return out


def grid_message(ns: int, origin_x: float, origin_y: float, cell: float, fields: dict[str, np.ndarray]) -> dict:
    """A foxglove.Grid of packed float32 fields, row 0 south, in the plan's ENU frame."""
    names = list(fields)
    ny, nx = fields[names[0]].shape
    packed = np.stack([fields[n].astype(np.float32) for n in names], axis=-1)
    return {"timestamp": stamp(ns), "frame_id": ENU_FRAME, "pose": identity_pose(origin_x, origin_y, 0.0),
            "column_count": nx, "cell_size": {"x": cell, "y": cell}, "row_stride": nx * 4 * len(names),
            "cell_stride": 4 * len(names),
            "fields": [{"name": n, "offset": 4 * i, "type": FLOAT32} for i, n in enumerate(names)],
            "data": base64.b64encode(np.ascontiguousarray(packed).tobytes()).decode()}


def subsample(shape: tuple[int, int], target: int) -> tuple[np.ndarray, np.ndarray]:
    """Row and column indices of about target × target evenly spread cells."""
    ny, nx = shape
    step = max(1, math.ceil(max(ny, nx) / target))
    return np.arange(step // 2, ny, step), np.arange(step // 2, nx, step)


INFO, WARNING, ERROR = 2, 3, 4  # foxglove.Log levels


def location_fix(ns: int, lat: float, lon: float, altitude: float = 0.0,
                 heading_deg: float | None = None) -> dict[str, Any]:
    """foxglove.LocationFix in WGS 84 (altitude negative below the surface; heading from north)."""
    fix: dict[str, Any] = {"timestamp": stamp(ns), "frame_id": "wgs84", "latitude": float(lat),
                           "longitude": float(lon), "altitude": float(altitude), "position_covariance": [0.0] * 9,
                           "position_covariance_type": 0}
    if heading_deg is not None:
        fix["heading"] = math.radians(float(heading_deg))
    return fix


def log_entry(ns: int, message: str, level: int = INFO, name: str = "glidermission") -> dict[str, Any]:
    """foxglove.Log."""
    return {"timestamp": stamp(ns), "level": level, "name": name, "file": "", "line": 0, "message": message}


def command_message(ns: int, waypoint: int, target: int, heading_deg: float, dive_depth_m: float, eta_s: float,
                    lat: float | None, lon: float | None) -> dict[str, Any]:
    """glidermission.Command: what the vehicle is told at a surfacing."""
    return {"timestamp": stamp(ns), "waypoint": int(waypoint), "target": int(target),
            "heading_deg": float(heading_deg), "dive_depth_m": float(dive_depth_m), "eta_s": float(eta_s),
            "latitude": 0.0 if lat is None else float(lat), "longitude": 0.0 if lon is None else float(lon)}
