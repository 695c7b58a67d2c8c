"""plan.json, the codec of the travel stage's result: one writer and one reader, side by side.

A plan folder is a mission package: plan.json holds the path, the mission (waypoints, deepest points, legs, sawtooth
and the vehicle's glide settings), the planner and the route, and names the grid the plan was made on (a grid-map
file beside it) by a relative path. Input paths are kept as provenance only. Numbers are written with Python's
shortest round-trip repr, so reading gives back exactly what was written.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from datetime import datetime
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..errors import InputFileError
from ..files import MB, loads, read_text
from ..ocean.gridfile import read_grid
from ..ocean.gridmap import GridMap
from ..ocean.snap import Snap
from ..ocean.spec import EnvironmentSpec
from ..plan.cellpath import CellPath
from ..plan.route import Stretch
from ..plan.spec import PlannerSpec
from ..plan.zone_files import Zone
from ..resources import schema_text
from ..timing import iso, mission_start
from ..travel.legs import Legs
from ..travel.mission import Apexes, GlideSettings, Mission, Trajectory, Waypoints
from .constraints_json import (
    read_stretch_records,
    read_via_records,
    read_zone_records,
    stretch_records,
    via_records,
    zone_records,
)
from .json_arrays import as_array, as_list
from .route_json import read_route, route_record

GRID_FILE = "grid.nc"
PLAN_FILE = "plan.json"


@dataclass(frozen=True)
class PlanPackage:
    """A plan as a whole: the grid it was made on, the path, the mission and how it was asked for."""

    grid: GridMap
    path: CellPath
    mission: Mission | None  # None when the path cannot be travelled (traditional A* against the current)
    start_cell: tuple[int, int]
    goal_cell: tuple[int, int]
    start_time: datetime
    vehicle: GlideSettings
    planner: PlannerSpec
    environment: EnvironmentSpec  # provenance: what was read to make the grid
    mission_file: Path | None = None
    grid_file: str = GRID_FILE
    departures: tuple[tuple[str, float | None], ...] = ()  # (departure UTC, travel time s) of a departure sweep
    start_snap: Snap | None = None  # how the start was put onto glidable water
    goal_snap: Snap | None = None
    zones: tuple[Zone, ...] = ()  # the no-go zones kept out of (their cells are the grid's nogo)
    vias: tuple[Snap, ...] = ()  # the via points, in the order flown
    stretches: tuple[Stretch, ...] = ()  # start → via 1 → … → goal, as planned
    via_order: str = "as-given"

    @property
    def stops(self) -> list[tuple[int, int]]:
        """The cells the route goes through, in order: start, via points, goal."""
        return [self.start_cell, *(v.cell for v in self.vias), self.goal_cell]


PATHS, PAIRS = ("grid", "currents", "bathymetry"), ("bbox", "currents_var")  # paths; tuples in the spec, JSON lists


def _provenance(env: EnvironmentSpec, mission_file: Path | None) -> dict[str, Any]:
    """Every field of the environment spec, paths made absolute; read back by `_environment`."""
    record = {f.name: getattr(env, f.name) for f in fields(env)}
    for key in PATHS:
        if record[key] is not None:
            record[key] = str(Path(record[key]).resolve())
    for key in PAIRS:
        if record[key] is not None:
            record[key] = list(record[key])
    record["mission"] = None if mission_file is None else str(Path(mission_file).resolve())
    return record


def _environment(record: dict[str, Any], grid: GridMap) -> EnvironmentSpec:
    """The environment spec `_provenance` wrote (a plan.json of an earlier version lacks some keys: defaults)."""
    values: dict[str, Any] = {}
    for f in fields(EnvironmentSpec):
        if f.name not in record:
            continue
        value = record[f.name]
        if value is not None and f.name in PATHS:
            value = Path(value)
        elif value is not None and f.name in PAIRS:
            value = tuple(value)
        values[f.name] = value
    values.setdefault("cell_size_m", grid.cell_size_m)
    return EnvironmentSpec(**values)


def waypoint_records(mission: Mission, start: datetime) -> list[dict[str, Any]]:
    """plan.json's waypoints: each surfacing with its command, dive and ETA."""
    w = mission.waypoints
    depth, dwell = np.where(w.surfaced, 0.0, mission.glide.climb_depth_m), w.dwell_s
    return [{
        "index": i,
        "kind": w.kind[i],
        "lat": None if w.lat is None else float(w.lat[i]),
        "lon": None if w.lon is None else float(w.lon[i]),
        "x_m": float(w.x_m[i]),
        "y_m": float(w.y_m[i]),
        "dive_depth_m": float(w.dive_depth_m[i]),
        "heading_deg": float(w.heading_deg[i]),
        "course_deg": float(w.course_deg[i]),
        "eta_s": float(w.eta_s[i]),
        "eta_utc": iso(start, w.eta_s[i]),
        "leg": int(w.leg[i]),
        "open_loop_miss_m": 0.0 if w.open_loop_miss_m is None else float(w.open_loop_miss_m[i]),
        "depth_m": float(depth[i]),
        "surface_time_s": float(dwell[i]),
    } for i in range(len(w))]


def mission_summary(mission: Mission) -> dict[str, Any]:
    """plan.json's summary: the figures a pilot checks first."""
    w = mission.waypoints
    shallowest, deepest = mission.dive_range_m
    chord = np.hypot(np.diff(w.x_m), np.diff(w.y_m))
    miss = np.zeros(len(chord)) if w.open_loop_miss_m is None else w.open_loop_miss_m[:-1]
    pct = 100.0 * miss / np.maximum(chord, 1e-9)
    return {
        "glide_frame": mission.glide.glide_frame,
        "open_loop_miss_median_pct": float(np.median(pct)) if pct.size else 0.0,
        "open_loop_miss_max_pct": float(pct.max()) if pct.size else 0.0,
        "waypoints": len(mission.waypoints),
        "legs": len(mission.legs.bounds),
        "inflection_points": len(mission.legs.bounds) + 1,
        "cycles": mission.cycle_count,
        "surfacings": mission.surfacings,
        "surface_time_s": mission.surface_time_s,
        "yos": mission.yos,
        "max_dive_depth_m": deepest,
        "min_dive_depth_m": shallowest,
        "travel_time_s": mission.travel_time_s,
    }


def _snap(snap: Snap | None) -> dict[str, Any] | None:
    return None if snap is None else {"distance_m": snap.distance_m, "moved_from": snap.moved_from}

def _unsnap(record: dict[str, Any] | None, cell: tuple[int, int]) -> Snap | None:
    return None if record is None else Snap(cell=cell, distance_m=float(record["distance_m"]),
                                            moved_from=record["moved_from"])


def _currents(package: PlanPackage) -> dict[str, Any]:
    """The forecast the plan flew through: one snapshot, or a series, and whether the mission outlasts it; which
    water's currents were filled into the product's coastal gap, and how."""
    grid, path = package.grid, package.path
    series = grid.series
    filled = {"fill": grid.fill, "filled_cells": grid.filled_cells}
    if series is None:
        return {"time_varying": False, "snapshots": 1, "first_utc": grid.time, "last_utc": grid.time,
                "outlasts_forecast_s": None, **filled}
    t0 = mission_start(series.t0, None)
    arrival = path.depart_s + (path.travel_time_s or 0.0)
    return {"time_varying": True, "snapshots": len(series), "first_utc": iso(t0), "last_utc": iso(t0, series.end_s),
            "depart_s": path.depart_s, "outlasts_forecast_s": max(0.0, arrival - series.end_s), **filled}


def plan_document(package: PlanPackage) -> dict[str, Any]:
    """plan.json as data (schemas/plan.schema.json)."""
    path, grid, start = package.path, package.grid, package.start_time
    doc: dict[str, Any] = {
        "glidermission_version": __version__,
        **route_record(path, grid, package.planner),
        "start_time": iso(start),
        "grid": {"file": package.grid_file, "rows": grid.rows, "cols": grid.cols, "cell_size_m": grid.cell_size_m,
                 "crs": grid.crs, "x0_m": float(grid.x[0]), "y0_m": float(grid.y[0]), "time": grid.time,
                 "min_glidable_depth_m": grid.min_depth_m, "too_shallow_cells": grid.too_shallow_cells,
                 "nogo_cells": grid.nogo_cells},
        "route": {"start_cell": list(package.start_cell), "goal_cell": list(package.goal_cell),
                  "start_snap": _snap(package.start_snap), "goal_snap": _snap(package.goal_snap),
                  "via": via_records(package.vias, grid), "via_order": package.via_order},
        "zones": zone_records(package.zones),
        "stretches": stretch_records(package.stretches, start),
        "vehicle": asdict(package.vehicle),
        "inputs": _provenance(package.environment, package.mission_file),
        "currents": _currents(package),
        "departures": [{"depart_utc": when, "travel_time_s": t} for when, t in package.departures],
        **dict.fromkeys(("summary", "waypoints", "apexes", "legs", "trajectory")),  # a mission's, when it has one
    }
    mission = package.mission
    if mission is not None:
        a, t = mission.apexes, mission.trajectory
        doc["summary"] = mission_summary(mission)
        doc["waypoints"] = waypoint_records(mission, start)
        doc["apexes"] = {"t_s": as_list(a.t_s), "x_m": as_list(a.x_m), "y_m": as_list(a.y_m), "lat": as_list(a.lat),
                         "lon": as_list(a.lon)}
        doc["legs"] = {"bounds": as_list(mission.legs.bounds), "shallowest_m": as_list(mission.legs.shallowest_m),
                       "dive_limit_m": as_list(mission.leg_limit_m)}
        doc["trajectory"] = {"t_s": as_list(t.t_s), "x_m": as_list(t.x_m), "y_m": as_list(t.y_m), "z_m": as_list(t.z_m),
                             "lat": as_list(t.lat), "lon": as_list(t.lon)}
    return doc


def _validate(doc: Any, where: Path) -> None:
    from jsonschema import Draft202012Validator

    errors = sorted(Draft202012Validator(loads(schema_text("plan.schema.json"))).iter_errors(doc),
                    key=lambda e: list(e.absolute_path))
    if errors:
        at = "/".join(str(p) for p in errors[0].absolute_path) or "(top level)"
        raise InputFileError(f"{where}: {at}: {errors[0].message}; this is not a plan.json of this version of "
                             "glidermission: re-run 'glidermission plan'")


def _mission(doc: dict[str, Any], vehicle: GlideSettings, crs: str | None) -> Mission | None:
    records = doc["waypoints"]
    if records is None:
        return None

    def column(key: str, dtype=float) -> np.ndarray | None:
        values = [r[key] for r in records]
        return None if values[0] is None else np.asarray(values, dtype=dtype)

    dwell = column("surface_time_s")  # None when no time is spent at the surface, as the plan made it
    waypoints = Waypoints(x_m=column("x_m"), y_m=column("y_m"), lat=column("lat"), lon=column("lon"),
                          dive_depth_m=column("dive_depth_m"), heading_deg=column("heading_deg"),
                          course_deg=column("course_deg"), eta_s=column("eta_s"), leg=column("leg", np.int64),
                          kind=tuple(r["kind"] for r in records), open_loop_miss_m=column("open_loop_miss_m"),
                          surface_s=dwell if dwell.any() else None)
    a, t, legs = doc["apexes"], doc["trajectory"], doc["legs"]
    apexes = Apexes(x_m=as_array(a["x_m"]), y_m=as_array(a["y_m"]), lat=as_array(a["lat"]), lon=as_array(a["lon"]),
                    t_s=as_array(a["t_s"]))
    trajectory = Trajectory(t_s=as_array(t["t_s"]), x_m=as_array(t["x_m"]), y_m=as_array(t["y_m"]),
                            z_m=as_array(t["z_m"]), lat=as_array(t["lat"]), lon=as_array(t["lon"]))
    bounds = np.asarray(legs["bounds"], dtype=np.int64).reshape(-1, 2)
    return Mission(waypoints=waypoints, apexes=apexes, trajectory=trajectory,
                   legs=Legs(bounds=bounds, shallowest_m=as_array(legs["shallowest_m"])),
                   leg_limit_m=as_array(legs["dive_limit_m"]), glide=vehicle,
                   travel_time_s=float(doc["summary"]["travel_time_s"]), crs=crs)


def _path(value: str | None) -> Path | None:
    return None if value is None else Path(value)


def plan_json_path(where: Path) -> Path:
    """A plan folder or its plan.json, as the user names either."""
    where = Path(where)
    return where / PLAN_FILE if where.is_dir() else where


def read_plan_package(where: Path) -> PlanPackage:
    """A plan folder (or its plan.json) and the grid it names, as written by plan_document."""
    path = plan_json_path(where)
    try:
        doc = loads(read_text(path, 64 * MB, "plan.json"))
    except FileNotFoundError:
        raise InputFileError(f"{path}: no plan.json here; run 'glidermission plan --out DIR' first") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise InputFileError(f"{path}: not a readable plan.json ({exc})") from None
    _validate(doc, path)
    grid_path = path.parent / doc["grid"]["file"]
    if not grid_path.is_file():
        raise InputFileError(f"{path}: the plan's grid {doc['grid']['file']} is missing beside it; copy the whole "
                             "plan folder, or re-run 'glidermission plan'")
    grid, g, vehicle = read_grid(grid_path), doc["grid"], GlideSettings(**doc["vehicle"])
    if grid.shape != (g["rows"], g["cols"]) or grid.crs != g["crs"] or \
            max(abs(grid.x[0] - g["x0_m"]), abs(grid.y[0] - g["y0_m"])) > 1e-3 * grid.cell_size_m:
        raise InputFileError(f"{grid_path}: not the grid {path.name} was planned on (a {grid.cols}x{grid.rows} grid, "
                             f"projection {grid.crs}, first cell at {grid.x[0]:.0f},{grid.y[0]:.0f} m; planned on "
                             f"{g['cols']}x{g['rows']}, {g['crs']}, {g['x0_m']:.0f},{g['y0_m']:.0f} m); re-run "
                             "'glidermission plan'")
    grid = grid.glidable_for(vehicle.min_water_m)
    i = doc["inputs"]
    env, planner = _environment(i, grid), PlannerSpec(**doc["planner"]["spec"])
    return PlanPackage(grid=grid, path=read_route(doc, planner, float(doc["currents"].get("depart_s", 0.0))),
                       mission=_mission(doc, vehicle, grid.crs),
                       start_cell=tuple(doc["route"]["start_cell"]), goal_cell=tuple(doc["route"]["goal_cell"]),
                       start_time=mission_start(doc["start_time"], None), vehicle=vehicle,
                       planner=planner, environment=env,
                       mission_file=_path(i.get("mission")),
                       grid_file=doc["grid"]["file"],
                       departures=tuple((d["depart_utc"], d["travel_time_s"]) for d in doc["departures"]),
                       start_snap=_unsnap(doc["route"].get("start_snap"), tuple(doc["route"]["start_cell"])),
                       goal_snap=_unsnap(doc["route"].get("goal_snap"), tuple(doc["route"]["goal_cell"])),
                       zones=read_zone_records(doc.get("zones", [])),
                       vias=read_via_records(doc["route"].get("via", [])),
                       stretches=read_stretch_records(doc.get("stretches", [])),
                       via_order=doc["route"].get("via_order", "as-given"))
