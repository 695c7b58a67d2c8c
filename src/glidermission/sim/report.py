"""sim.json: what happened on a simulated run, with the inputs and commands needed to replay it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputFileError
from ..ocean.geo import Projection
from ..travel.mission import Mission
from .commander import Command
from .run import SimRun


def _latlon(crs: str | None, x: np.ndarray, y: np.ndarray) -> tuple[list | None, list | None]:
    if crs is None:
        return None, None
    lat, lon = Projection(crs).latlon(x, y)
    return np.atleast_1d(lat).tolist(), np.atleast_1d(lon).tolist()


def sim_document(mission: Mission, run: SimRun, inputs: dict[str, Any],
                 replans: list[dict[str, Any]] | None = None) -> dict[str, Any]:
    """sim.json as data: every surfacing against where it was bound, the commands, the re-plans, the events and
    the 3-D track."""
    xs = np.array([s.x_m for s in run.surfacings])
    ys = np.array([s.y_m for s in run.surfacings])
    lat, lon = _latlon(mission.crs, xs, ys)
    px = np.array([s.planned_xy[0] for s in run.surfacings])
    py = np.array([s.planned_xy[1] for s in run.surfacings])
    plat, plon = _latlon(mission.crs, px, py)
    surfacings = []
    for i, s in enumerate(run.surfacings):
        j = s.planned_index
        c = s.command
        surfacings.append({
            "index": s.index,
            "t_s": s.t_s,
            "planned": {"waypoint": j, "x_m": float(px[i]), "y_m": float(py[i]),
                        "lat": None if plat is None else plat[i], "lon": None if plon is None else plon[i]},
            "actual": {"x_m": s.x_m, "y_m": s.y_m, "lat": None if lat is None else lat[i],
                       "lon": None if lon is None else lon[i]},
            "error_m": s.error_m,
            "command": None if c is None else {"heading_deg": c.heading_deg, "dive_depth_m": c.dive_depth_m,
                                               "target": c.target, "note": c.note,
                                               "target_xy_m": None if c.target_xy is None else list(c.target_xy),
                                               "expect_xy_m": None if c.expect_xy is None else list(c.expect_xy)},
            "events": list(s.events),
        })
    t = run.trace
    return {
        "arrived": run.arrived,
        "outcome": run.outcome,
        "final_error_m": run.final_error_m,
        "duration_s": run.duration_s,
        "planned_travel_time_s": mission.travel_time_s,
        "surfacings": surfacings,
        "events": run.events,
        "replans": replans or [],
        "inputs": inputs,
        "track": {"t_s": t.t_s.tolist(), "x_m": t.x_m.tolist(), "y_m": t.y_m.tolist(), "z_m": t.z_m.tolist()},
    }


def _xy(value: list | None) -> tuple[float, float] | None:
    return None if value is None else (float(value[0]), float(value[1]))


def read_replay(path: Path) -> tuple[dict[str, Any], list[Command]]:
    """The inputs and the commands of a recorded run."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        commands = [Command(float(c["heading_deg"]), float(c["dive_depth_m"]), int(c["target"]), c.get("note", ""),
                            _xy(c.get("target_xy_m")), _xy(c.get("expect_xy_m")))
                    for c in (s["command"] for s in doc["surfacings"]) if c is not None]
        return doc["inputs"], commands
    except FileNotFoundError:
        raise InputFileError(f"{path}: no such sim.json") from None
    except (OSError, json.JSONDecodeError, KeyError, TypeError, ValueError) as exc:
        raise InputFileError(f"{path}: not a sim.json written by 'glidermission simulate' ({exc})") from None
