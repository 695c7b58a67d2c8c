"""The plan as the simulator reads it back from plan.json: waypoints, commands, glide limits, inputs."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputFileError


@dataclass(frozen=True)
class PlannedMission:
    x_m: np.ndarray
    y_m: np.ndarray
    lat: np.ndarray | None
    lon: np.ndarray | None
    dive_depth_m: np.ndarray
    heading_deg: np.ndarray
    eta_s: np.ndarray
    speed_mps: float
    glide_ratio: float
    max_depth_m: float
    bottom_clearance_m: float
    travel_time_s: float
    cell_size_m: float
    crs: str | None
    start_time: str
    inputs: dict[str, Any]
    source: Path
    trajectory: dict[str, np.ndarray]  # the planned sawtooth: t_s, x_m, y_m, z_m

    def __len__(self) -> int:
        return len(self.x_m)


def read_planned(plan: Path) -> PlannedMission:
    """plan.json from an output folder (or the file itself)."""
    path = Path(plan)
    if path.is_dir():
        path = path / "plan.json"
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputFileError(f"{path}: no plan.json here; run 'glidermission plan --out DIR' first") from None
    except (OSError, json.JSONDecodeError) as exc:
        raise InputFileError(f"{path}: not a readable plan.json ({exc})") from None
    if not isinstance(doc, dict) or not doc.get("waypoints"):
        raise InputFileError(f"{path}: this plan has no waypoints (an infeasible path?); nothing to fly")
    try:
        w = doc["waypoints"]
        summary = doc["summary"]

        def column(key: str) -> np.ndarray:
            return np.array([p[key] for p in w], dtype=float)

        geographic = w[0]["lat"] is not None
        return PlannedMission(
            x_m=column("x_m"), y_m=column("y_m"), lat=column("lat") if geographic else None,
            lon=column("lon") if geographic else None, dive_depth_m=column("dive_depth_m"),
            heading_deg=column("heading_deg"), eta_s=column("eta_s"), speed_mps=float(doc["inputs"]["speed_mps"]),
            glide_ratio=float(summary["glide_ratio"]), max_depth_m=float(summary["max_depth_m"]),
            bottom_clearance_m=float(summary["bottom_clearance_m"]), travel_time_s=float(doc["travel_time_s"]),
            cell_size_m=float(doc["grid"]["cell_size_m"]), crs=doc["grid"].get("crs"),
            start_time=doc["start_time"], inputs=doc["inputs"], source=path,
            trajectory={k: np.asarray(doc["trajectory"][k], dtype=float) for k in ("t_s", "x_m", "y_m", "z_m")})
    except (KeyError, TypeError, ValueError) as exc:
        raise InputFileError(f"{path}: plan.json is missing {exc}; re-run 'glidermission plan'") from None
