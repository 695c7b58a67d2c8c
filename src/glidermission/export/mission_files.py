"""MAVLink mission files: QGC WPL 110 (`.waypoints`) and QGroundControl's `.plan`, written and read."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from ..errors import InputFileError
from ..files import MB, read_text
from ..plan.zone_files import Zone
from ..plan.zones import zone_polygons
from .mavlink_items import MAV_CMD_NAV_WAYPOINT, MAX_WIRE_ITEMS, MissionItem, item_problem

MAV_TYPE_SUBMARINE = 12
MAV_AUTOPILOT_ARDUPILOTMEGA = 3


def _num(value: float) -> str:
    return "nan" if math.isnan(value) else f"{value:.8g}"


def waypoints_text(items: list[MissionItem]) -> str:
    """QGC WPL 110: tab-separated, 12 fields, 8 decimals of a degree (about 1 mm)."""
    lines = ["QGC WPL 110"]
    for it in items:
        p1, p2, p3, p4 = it.params
        lines.append("\t".join([str(it.seq), str(it.current), str(it.frame), str(it.command), _num(p1), _num(p2),
                                _num(p3), _num(p4), f"{it.lat:.8f}", f"{it.lon:.8f}", f"{it.alt:.6f}",
                                str(it.autocontinue)]))
    return "\n".join(lines) + "\n"


def _float(text: str, path: Path, line: int) -> float:
    try:
        return float(text)
    except ValueError:
        raise InputFileError(f"{path}:{line}: '{text}' is not a number") from None


def read_waypoints(path: Path) -> list[MissionItem]:
    """A QGC WPL 110 file read back into items, refusing what is malformed with its line."""
    path = Path(path)
    try:
        lines = read_text(path, 16 * MB, "QGC WPL mission file").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputFileError(f"{path}: cannot read this mission file ({exc})") from None
    if not lines or not lines[0].startswith("QGC WPL 110"):
        raise InputFileError(f"{path}:1: not a QGC WPL 110 file (the first line must be 'QGC WPL 110')")
    items = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = line.split("\t")
        if len(fields) != 12:
            raise InputFileError(f"{path}:{number}: {len(fields)} tab-separated fields, a mission item needs 12")
        try:
            seq, current, frame, command = (int(f) for f in fields[:4])
            autocontinue = int(fields[11])
        except ValueError:
            raise InputFileError(f"{path}:{number}: index, current, frame, command and autocontinue must be "
                                 "integers") from None
        p = [_float(f, path, number) for f in fields[4:11]]
        if seq != len(items):
            raise InputFileError(f"{path}:{number}: item index {seq}, expected {len(items)}")
        item = MissionItem(seq, command, frame, (p[0], p[1], p[2], p[3]), p[4], p[5], p[6], current, autocontinue)
        problem = item_problem(item)
        if problem is not None:
            raise InputFileError(f"{path}:{number}: {problem}")
        items.append(item)
        if len(items) > MAX_WIRE_ITEMS:
            raise InputFileError(f"{path}: more than {MAX_WIRE_ITEMS} items, more than MAVLink can count")
    if not items:
        raise InputFileError(f"{path}: the mission has no items")
    return items


def _fence(zones: tuple[Zone, ...]) -> list[dict[str, Any]]:
    """The no-go zones as QGroundControl exclusion polygons ([lat, lon] vertices, the ring not closed); a fence
    has no holes, so a zone's holes are left out (the fence is the stricter)."""
    return [{"inclusion": False, "version": 1, "polygon": [[float(lat), float(lon)] for lon, lat in rings[0][:-1]]}
            for zone in zones for rings in zone_polygons(zone)]


def plan_file(items: list[MissionItem], speed_mps: float, zones: tuple[Zone, ...] = ()) -> dict[str, Any]:
    """QGroundControl .plan: items after home, 7 params each (null = NaN), home in plannedHomePosition."""
    home = items[0]
    entries = []
    for it in items[1:]:
        params = [*it.params, it.lat, it.lon, it.alt]
        entries.append({"type": "SimpleItem", "command": it.command, "frame": it.frame,
                        "params": [None if math.isnan(p) else p for p in params],
                        "autoContinue": bool(it.autocontinue), "doJumpId": it.seq})
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "glidermission",
        "mission": {
            "version": 2,
            "firmwareType": MAV_AUTOPILOT_ARDUPILOTMEGA,
            "vehicleType": MAV_TYPE_SUBMARINE,
            "cruiseSpeed": speed_mps,
            "hoverSpeed": speed_mps,
            "plannedHomePosition": [home.lat, home.lon, home.alt],
            "items": entries,
        },
        "geoFence": {"circles": [], "polygons": _fence(zones), "version": 2},
        "rallyPoints": {"points": [], "version": 2},
    }


def read_plan(path: Path) -> list[MissionItem]:
    """Read a .plan as QGroundControl would: home from plannedHomePosition, then the SimpleItems."""
    path = Path(path)
    try:
        doc = json.loads(read_text(path, 64 * MB, "QGroundControl .plan"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputFileError(f"{path}: not a readable QGroundControl plan ({exc})") from None
    from jsonschema import Draft202012Validator

    from ..resources import schema_text

    errors = list(Draft202012Validator(json.loads(schema_text("qgc-plan.schema.json"))).iter_errors(doc))
    if errors:
        where = "/".join(str(p) for p in errors[0].absolute_path) or "(top level)"
        raise InputFileError(f"{path}: {where}: {errors[0].message}; this is not a QGroundControl .plan file")
    mission = doc["mission"]
    lat, lon, alt = mission["plannedHomePosition"]
    items = [MissionItem(0, MAV_CMD_NAV_WAYPOINT, 3, (0.0, 0.0, 0.0, float("nan")), lat, lon, alt, current=1)]
    for entry in mission["items"]:
        p = [float("nan") if v is None else float(v) for v in entry["params"]]
        items.append(MissionItem(len(items), entry["command"], entry["frame"], (p[0], p[1], p[2], p[3]), p[4], p[5],
                                 p[6], 0, int(entry.get("autoContinue", True))))
    if len(items) > MAX_WIRE_ITEMS:
        raise InputFileError(f"{path}: more than {MAX_WIRE_ITEMS} items, more than MAVLink can count")
    for item in items:
        problem = item_problem(item)
        if problem is not None:
            where = "plannedHomePosition" if item.seq == 0 else f"mission/items/{item.seq - 1}"
            raise InputFileError(f"{path}: {where}: {problem}")
    return items


def read_plan_zones(path: Path) -> tuple[Zone, ...]:
    """The exclusion polygons of a .plan's geoFence, as no-go zones (read_plan has checked the file)."""
    from shapely.geometry import Polygon

    doc = json.loads(read_text(Path(path), 64 * MB, "QGroundControl .plan"))
    fences = [p for p in doc["geoFence"]["polygons"] if isinstance(p, dict) and p.get("inclusion") is False]
    try:
        return tuple(Zone(f"fence polygon {k + 1}", Path(path).name, Polygon([(lon, lat) for lat, lon in p["polygon"]]))
                     for k, p in enumerate(fences))
    except (KeyError, TypeError, ValueError) as exc:
        raise InputFileError(f"{path}: geoFence/polygons: not a list of [lat, lon] vertices ({exc})") from None


def read_mission_file(path: Path) -> list[MissionItem]:
    """A mission folder (its mission.plan or mission.waypoints), a .waypoints or a .plan file."""
    path = Path(path)
    if path.is_dir():
        for name in ("mission.waypoints", "mission.plan"):
            if (path / name).exists():
                return read_mission_file(path / name)
        raise InputFileError(f"{path}: no mission.waypoints or mission.plan in this folder; run 'glidermission plan'")
    if not path.exists():
        raise InputFileError(f"{path}: no such mission file")
    return read_plan(path) if path.suffix == ".plan" else read_waypoints(path)
