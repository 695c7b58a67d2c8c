"""The one MAVLink item list of a mission: files and the uploader all use it.

Home (item 0) is the start at the surface; one DO_CHANGE_SPEED carries the still-water speed; then each
glide cycle is two NAV_WAYPOINTs: its deepest point (altitude −dive depth, p4 = heading to hold) and the
next surfacing waypoint (altitude 0). Depth is negated only here (ArduSub: depth is negative altitude).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import OptionError
from ..travel import Mission

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_DO_CHANGE_SPEED = 178
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
MAV_FRAME_GLOBAL_RELATIVE_ALT_INT = 6
SPEED_TYPE_AIRSPEED = 0  # through-water speed is the vehicle's "airspeed"


@dataclass(frozen=True)
class MissionItem:
    """A mission item as in a file: float degrees, frame 3; the link converts to _INT and frame 6."""

    seq: int
    command: int
    frame: int
    params: tuple[float, float, float, float]
    lat: float
    lon: float
    alt: float
    current: int = 0
    autocontinue: int = 1

    def same_as(self, other: MissionItem, degrees: float = 1e-7, metres: float = 1e-3) -> bool:
        """Equal as a vehicle would hold it: 1e-7° (the _INT encoding) and millimetres."""

        def close(a: float, b: float, tol: float) -> bool:
            return (math.isnan(a) and math.isnan(b)) or abs(a - b) <= tol

        return (self.seq == other.seq and self.command == other.command
                and all(close(a, b, 1e-4) for a, b in zip(self.params, other.params))
                and close(self.lat, other.lat, degrees) and close(self.lon, other.lon, degrees)
                and close(self.alt, other.alt, metres))


def mission_items(mission: Mission) -> list[MissionItem]:
    w = mission.waypoints
    a = mission.apexes
    if w.lat is None or a.lat is None:
        raise OptionError("the grid has no geographic reference (crs), so the mission has no latitudes and "
                          "longitudes for MAVLink; plan on real data or on a grid file with a crs")
    nan = float("nan")
    frame = MAV_FRAME_GLOBAL_RELATIVE_ALT
    items = [
        MissionItem(0, MAV_CMD_NAV_WAYPOINT, frame, (0.0, 0.0, 0.0, nan), float(w.lat[0]), float(w.lon[0]), 0.0,
                    current=1),
        MissionItem(1, MAV_CMD_DO_CHANGE_SPEED, frame, (SPEED_TYPE_AIRSPEED, mission.glide.speed_mps, -1.0, 0.0),
                    0.0, 0.0, 0.0),
    ]
    for k in range(mission.cycle_count):
        items.append(MissionItem(len(items), MAV_CMD_NAV_WAYPOINT, frame, (0.0, 0.0, 0.0, float(w.heading_deg[k])),
                                 float(a.lat[k]), float(a.lon[k]), -float(w.dive_depth_m[k])))
        items.append(MissionItem(len(items), MAV_CMD_NAV_WAYPOINT, frame, (0.0, 0.0, 0.0, nan),
                                 float(w.lat[k + 1]), float(w.lon[k + 1]), 0.0))
    return items
