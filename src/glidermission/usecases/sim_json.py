"""sim.json, the codec of a simulation: one writer and one reader, side by side.

It holds every surfacing against where it was bound, the commands issued, the re-plans, the events and the 3-D
track, and the request and plan fingerprint that replay it exactly.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputFileError
from ..export.plan_json import plan_json_path, waypoint_records
from ..files import MB, loads, read_text
from ..ocean.geo import Projection
from ..ocean.spec import TruthSpec
from ..sim.commander import Command
from .sim_spec import ReplanSpec, SimRequest, Simulation

PATHS = ("currents", "grid", "bathymetry")


@dataclass(frozen=True)
class Replayed:
    """What a sim.json gives back to replay its run: the request, the commands issued and the plan's sha256."""

    request: SimRequest
    commands: list[Command]
    fingerprint: str | None


def _latlon(crs: str | None, x: np.ndarray, y: np.ndarray) -> tuple[list | None, list | None]:
    if crs is None:
        return None, None
    lat, lon = Projection(crs).latlon(x, y)
    return np.atleast_1d(lat).tolist(), np.atleast_1d(lon).tolist()


def _request_record(request: SimRequest) -> dict[str, Any]:
    truth = {k: (str(Path(v).resolve()) if isinstance(v, Path) else v) for k, v in asdict(request.truth).items()}
    truth["depths_m"] = list(request.truth.depths_m)
    replan = None if request.replan is None else {
        "forecasts": [str(Path(f).resolve()) for f in request.replan.forecasts], "every": request.replan.every}
    return {"plan": str(plan_json_path(request.plan).resolve()), "mode": request.mode, "dt_s": request.dt,
            "truth": truth, "replan": replan}


def _request(record: dict[str, Any]) -> SimRequest:
    t = dict(record["truth"])
    for key in PATHS:
        t[key] = None if t.get(key) is None else Path(t[key])
    t["depths_m"] = tuple(float(d) for d in t.get("depths_m", ()))
    r = record.get("replan")
    replan = None if r is None else ReplanSpec(tuple(Path(f) for f in r["forecasts"]), r["every"])
    return SimRequest(plan=Path(record["plan"]), mode=record["mode"], dt=float(record["dt_s"]), truth=TruthSpec(**t),
                      replan=replan)


def _command(c: Command | None) -> dict[str, Any] | None:
    if c is None:
        return None
    return {"heading_deg": c.heading_deg, "dive_depth_m": c.dive_depth_m, "target": c.target, "note": c.note,
            "target_xy_m": None if c.target_xy is None else list(c.target_xy),
            "expect_xy_m": None if c.expect_xy is None else list(c.expect_xy), "surfaces": c.surfaces,
            "surface_s": c.surface_s}


def _xy(value: list | None) -> tuple[float, float] | None:
    return None if value is None else (float(value[0]), float(value[1]))


def sim_document(sim: Simulation) -> dict[str, Any]:
    """sim.json as data."""
    mission, run = sim.package.mission, sim.run
    xs = np.array([s.x_m for s in run.surfacings])
    ys = np.array([s.y_m for s in run.surfacings])
    lat, lon = _latlon(mission.crs, xs, ys)
    px = np.array([s.planned_xy[0] for s in run.surfacings])
    py = np.array([s.planned_xy[1] for s in run.surfacings])
    plat, plon = _latlon(mission.crs, px, py)
    surfacings = [{
        "index": s.index,
        "t_s": s.t_s,
        "planned": {"waypoint": s.planned_index, "x_m": float(px[i]), "y_m": float(py[i]),
                    "lat": None if plat is None else plat[i], "lon": None if plon is None else plon[i]},
        "actual": {"x_m": s.x_m, "y_m": s.y_m, "lat": None if lat is None else lat[i],
                   "lon": None if lon is None else lon[i]},
        "error_m": s.error_m,
        "surfaced": s.surfaced,
        "command": _command(s.command),
        "events": list(s.events),
    } for i, s in enumerate(run.surfacings)]
    start = sim.package.start_time
    replans = [{"t_s": r.t_s, "fix": {"x_m": r.fix[0], "y_m": r.fix[1]}, "forecast": r.forecast,
                "travel_time_s": r.travel_time_s, "note": r.reason,
                "waypoints": None if r.mission is None else waypoint_records(r.mission, start)} for r in sim.replans]
    t = run.trace
    doc = {
        "arrived": run.arrived,
        "outcome": run.outcome,
        "final_error_m": run.final_error_m,
        "duration_s": run.duration_s,
        "planned_travel_time_s": mission.travel_time_s,
        "surfacings": surfacings,
        "events": [asdict(e) for e in run.events],
        "replans": replans,
        "inputs": {**_request_record(sim.request), "plan_sha256": sim.fingerprint},
        "track": {"t_s": t.t_s.tolist(), "x_m": t.x_m.tolist(), "y_m": t.y_m.tolist(), "z_m": t.z_m.tolist()},
    }
    if sim.replay_of is not None:
        doc["replay_of"] = str(Path(sim.replay_of).resolve())
    return doc


def read_replay(path: Path) -> Replayed:
    """The request, the commands and the plan fingerprint of a recorded run."""
    path = Path(path)
    try:
        doc = loads(read_text(path, 64 * MB, "sim.json"))
        commands = [Command(float(c["heading_deg"]), float(c["dive_depth_m"]), int(c["target"]), c.get("note", ""),
                            _xy(c.get("target_xy_m")), _xy(c.get("expect_xy_m")), bool(c.get("surfaces", True)),
                            float(c.get("surface_s", 0.0)))
                    for c in (s["command"] for s in doc["surfacings"]) if c is not None]
        inputs = doc["inputs"]
        return Replayed(_request(inputs), commands, inputs.get("plan_sha256"))
    except FileNotFoundError:
        raise InputFileError(f"{path}: no such sim.json") from None
    except (OSError, KeyError, TypeError, ValueError) as exc:  # JSONDecodeError is a ValueError
        raise InputFileError(f"{path}: not a sim.json written by 'glidermission simulate' ({exc})") from None
