"""The one MAVLink item list of a mission: files and the uploader all use it.

Home (item 0) is the start at the surface; one DO_CHANGE_SPEED carries the still-water speed; then each
glide cycle is two NAV_WAYPOINTs: its deepest point (altitude −dive depth, p4 = heading to hold) and where it
ends: a surfacing at altitude 0, or a yo's top underwater at altitude −climb depth. A surfacing with a surface
time is followed by a NAV_LOITER_TIME there (p1 = seconds). A via point's surfacing carries an acceptance radius
(p2 = VIA_RADIUS_M): it must be reached, never passed by. Depth is negated only here (ArduSub: depth is negative
altitude).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import OptionError, PlanningError
from ..travel.legs import Legs
from ..travel.mission import Apexes, GlideSettings, Mission, Trajectory, Waypoints

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_LOITER_TIME = 19
MAV_CMD_DO_CHANGE_SPEED = 178
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
MAV_FRAME_GLOBAL_RELATIVE_ALT_INT = 6
SPEED_TYPE_AIRSPEED = 0  # through-water speed is the vehicle's "airspeed"
VIA_RADIUS_M = 500.0  # a via point is reached within this (half a cell of the default grid)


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

        def close(a: float, b: float, tol: float) -> bool:  # a hair over tol: one step of the encoding, rounded
            return (math.isnan(a) and math.isnan(b)) or abs(a - b) <= tol * (1 + 1e-6)

        return (self.seq == other.seq and self.command == other.command
                and all(close(a, b, 1e-4) for a, b in zip(self.params, other.params))
                and close(self.lat, other.lat, degrees) and close(self.lon, other.lon, degrees)
                and close(self.alt, other.alt, metres))


MAX_WIRE_ITEMS = 65_535  # MISSION_COUNT is a uint16
SPEEDS = (0.01, 5.0)  # m/s a vehicle may be told to fly (travel.settings.PLAUSIBLE)
LOITER_S = 86_400.0  # the longest time at the surface an item may ask for
DEEPEST_M = 11_000.0  # the deepest ocean: an altitude below −this is not a depth


def item_problem(item: MissionItem) -> str | None:
    """What makes an item one no glider can hold (None: it is fine): what the wire cannot carry, or values out of
    range. Commands other than ours are the vehicle's to refuse."""
    if not (0 <= item.command <= 65_535 and 0 <= item.frame <= 255):
        return f"command {item.command} or frame {item.frame} does not fit MAVLink (0-65535, 0-255)"
    if item.current not in (0, 1) or item.autocontinue not in (0, 1):
        return "current and autocontinue must be 0 or 1"
    if any(math.isinf(v) or abs(v) > 1e9 for v in item.params if not math.isnan(v)):
        return "a parameter is infinite or beyond 1e9"
    if not all(math.isfinite(v) for v in (item.lat, item.lon, item.alt)):
        return "latitude, longitude and altitude must be finite numbers"
    if not (-90.0 <= item.lat <= 90.0 and -180.0 <= item.lon <= 180.0):
        return f"position {item.lat}, {item.lon} is not a latitude in [-90, 90] and a longitude in [-180, 180]"
    if not -DEEPEST_M <= item.alt <= 1000.0:
        return f"altitude {item.alt} m is out of range for a glider (−{DEEPEST_M:.0f} to 1000 m)"
    wrong = param_out_of_range(item)
    return None if wrong is None else wrong[1]


# (command, its name, parameter index, lowest, highest, unit and why, whether NaN means "none" and is fine)
PARAM_RANGES = (
    (MAV_CMD_DO_CHANGE_SPEED, "DO_CHANGE_SPEED", 1, *SPEEDS, "m/s (gliders fly 0.2-0.5 m/s, hybrid AUVs up to 2)",
     False),
    (MAV_CMD_NAV_LOITER_TIME, "NAV_LOITER_TIME", 0, 0.0, LOITER_S, "s at the surface", False),
    (MAV_CMD_NAV_WAYPOINT, "NAV_WAYPOINT", 3, -360.0, 360.0, "degrees of heading (or none)", True),
)


def param_out_of_range(item: MissionItem) -> tuple[int, str] | None:
    """The parameter (0-based) of one of our commands that no glider can keep, and why; None when all can be (a
    speed of 1e-6 m/s would start a flight that never flies nor ends)."""
    for command, name, k, low, high, unit, none_ok in PARAM_RANGES:
        value = item.params[k]
        if item.command == command and not (low <= value <= high or (none_ok and math.isnan(value))):
            return k, f"{name} parameter {k + 1} is {value:g}: give {low:g}..{high:g} {unit}"
    return None


def item_count(mission: Mission) -> int:
    """How many MAVLink mission items `mission_items` makes of a mission: home, the speed, two per cycle, and a
    loiter at each surfacing with a surface time."""
    return 2 * mission.cycle_count + 2 + int((mission.waypoints.dwell_s[1:-1] > 0).sum())


def mission_items(mission: Mission) -> list[MissionItem]:
    """The MAVLink mission of a plan: home, the speed, then per cycle its deepest point and surfacing."""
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
    surfaced, dwell, top = w.surfaced, w.dwell_s, mission.glide.climb_depth_m
    for k in range(mission.cycle_count):
        items.append(MissionItem(len(items), MAV_CMD_NAV_WAYPOINT, frame, (0.0, 0.0, 0.0, float(w.heading_deg[k])),
                                 float(a.lat[k]), float(a.lon[k]), -float(w.dive_depth_m[k])))
        end = (float(w.lat[k + 1]), float(w.lon[k + 1]))
        radius = VIA_RADIUS_M if w.kind[k + 1] == "via" else 0.0
        items.append(MissionItem(len(items), MAV_CMD_NAV_WAYPOINT, frame, (0.0, radius, 0.0, nan), *end,
                                 0.0 if surfaced[k + 1] else -top))
        if k + 1 < mission.cycle_count and dwell[k + 1] > 0:
            items.append(MissionItem(len(items), MAV_CMD_NAV_LOITER_TIME, frame, (float(dwell[k + 1]), 0.0, 0.0, nan),
                                     *end, 0.0))
    return items


def mission_from_items(items: list[MissionItem], glide: GlideSettings, crs: str,
                       position: tuple[float, float] | None = None) -> tuple[Mission, list[int]]:
    """The glider encoding read back into a Mission, and the item index of each surfacing (home first).

    A vehicle knows only what the items say: the surfacings, each cycle's dive depth and heading, and
    the speed (DO_CHANGE_SPEED wins over the vehicle's own); ETAs are the still-water estimate along the
    straight route and there are no legs (no cell path). A surfacing with no dive before it, or a dive
    with no surfacing after it, cannot be flown and is refused by item number. Home is item 0 when that is a
    waypoint at the surface (ArduPilot's missions); a mission without one (PX4's, as MAVSDK sends them to an
    autopilot it does not know as ArduPilot) starts from the vehicle's `position`.
    """
    from ..ocean.geo import Projection

    speed = glide.speed_mps
    home = bool(items) and items[0].command == MAV_CMD_NAV_WAYPOINT and items[0].alt >= 0
    if not home and position is None:
        raise PlanningError("the mission has no home (item 0 at the surface) and the vehicle no position")
    start = (items[0].lat, items[0].lon) if home else position
    lats, lons, seqs, dives, headings, apex_lat, apex_lon = [start[0]], [start[1]], [0 if home else -1], [], [], [], []
    tops, dwell, vias = [0.0], [0.0], [False]
    apex: MissionItem | None = None
    for item in items[1:] if home else items:
        if item.command == MAV_CMD_DO_CHANGE_SPEED:
            speed = float(item.params[1])
        elif item.command == MAV_CMD_NAV_LOITER_TIME and apex is None and tops[-1] == 0 and len(seqs) > 1:
            dwell[-1] = max(float(item.params[0]), 0.0) if math.isfinite(item.params[0]) else 0.0
        elif item.command != MAV_CMD_NAV_WAYPOINT:
            continue
        elif apex is None:
            if item.alt >= 0:
                raise PlanningError(f"item {item.seq}: a surfacing with no dive before it; a glide cycle is a "
                                    "dive item (altitude below 0) then a surfacing (altitude 0) or a yo's top")
            apex = item
        else:
            if -item.alt >= -apex.alt:
                raise PlanningError(f"item {item.seq}: a second dive before surfacing (item {apex.seq} dives "
                                    "already, and a yo's top must be shallower than its dive)")
            dives.append(-float(apex.alt))
            headings.append(float(apex.params[3]))
            apex_lat.append(apex.lat)
            apex_lon.append(apex.lon)
            lats.append(item.lat)
            lons.append(item.lon)
            seqs.append(item.seq)
            tops.append(max(-float(item.alt), 0.0))
            vias.append(item.alt >= 0 and item.params[1] > 0)
            dwell.append(0.0)
            apex = None
    if apex is not None:
        raise PlanningError(f"item {apex.seq}: a dive with no surfacing after it")
    if not dives:
        raise PlanningError("the mission has no glide cycle (a dive item followed by a surfacing)")
    if not (speed > 0 and math.isfinite(speed)):
        raise PlanningError(f"the mission's speed {speed:g} m/s is not a positive number")
    projection = Projection(crs)
    x, y = (np.asarray(c, dtype=float) for c in projection.forward(np.array(lons), np.array(lats)))
    ax, ay = (np.asarray(c, dtype=float) for c in projection.forward(np.array(apex_lon), np.array(apex_lat)))
    course = np.degrees(np.arctan2(np.diff(x), np.diff(y))) % 360.0
    heading = np.array(headings)
    heading = np.where(np.isfinite(heading), heading, course)
    length = np.hypot(np.diff(x), np.diff(y))
    stay = np.array(dwell)
    eta = np.concatenate([[0.0], np.cumsum(length / speed + stay[:-1])])
    n = len(x)
    kinds = tuple("yo" if top else "via" if via else "surfacing" for top, via in zip(tops[1:-1], vias[1:-1]))
    waypoints = Waypoints(x_m=x, y_m=y, lat=np.array(lats), lon=np.array(lons),
                          dive_depth_m=np.append(np.array(dives), 0.0), heading_deg=np.append(heading, heading[-1]),
                          course_deg=np.append(course, course[-1]), eta_s=eta, leg=np.zeros(n, dtype=np.int64),
                          kind=("start",) + kinds + ("goal",), surface_s=stay if stay.any() else None)
    climb = max(tops) if max(tops) > 0 else glide.climb_depth_m
    mid = (eta[:-1] + eta[1:]) / 2.0
    apexes = Apexes(x_m=ax, y_m=ay, lat=np.array(apex_lat), lon=np.array(apex_lon), t_s=mid)
    zig = np.stack([eta[:-1], mid], axis=1).ravel()
    trajectory = Trajectory(t_s=np.append(zig, eta[-1]), x_m=np.append(np.stack([x[:-1], ax], 1).ravel(), x[-1]),
                            y_m=np.append(np.stack([y[:-1], ay], 1).ravel(), y[-1]),
                            z_m=np.append(np.stack([np.zeros(n - 1), dives], 1).ravel(), 0.0), lat=None, lon=None)
    mission = Mission(waypoints=waypoints, apexes=apexes, trajectory=trajectory,
                      legs=Legs(bounds=np.zeros((0, 2), dtype=np.int64), shallowest_m=np.zeros(0)),
                      leg_limit_m=np.zeros(0), glide=replace(glide, speed_mps=speed, climb_depth_m=climb),
                      travel_time_s=float(eta[-1]),
                      crs=crs)
    return mission, seqs
