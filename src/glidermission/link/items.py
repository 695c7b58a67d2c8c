"""Mission items on the wire: MISSION_ITEM_INT with frame 6 and 1e-7° integers; MISSION_ITEM accepted too."""

from __future__ import annotations

import math
from typing import Any

from ..export.mavlink_items import (
    DEEPEST_M,
    MAV_CMD_DO_CHANGE_SPEED,
    MAV_CMD_NAV_LOITER_TIME,
    MAV_CMD_NAV_WAYPOINT,
    MissionItem,
    item_problem,
    param_out_of_range,
)

INT_FRAME = {0: 5, 3: 6, 10: 11}  # float-degree frame -> its _INT twin
FLOAT_FRAME = {v: k for k, v in INT_FRAME.items()}
ACCEPTED_FRAMES = set(INT_FRAME) | set(FLOAT_FRAME) | {2}  # 2 = MAV_FRAME_MISSION for DO_ commands


def send_item(mav: Any, target: tuple[int, int], item: MissionItem, frame: int | None = None, kind: int = 0) -> None:
    """One mission item on the link, in the frame MAVLink carries it in (or in `frame`: the one it came in), of
    mission type `kind` (0 the mission, 1 the fence)."""
    frame = INT_FRAME.get(item.frame, item.frame) if frame is None else frame
    mav.mission_item_int_send(target[0], target[1], item.seq, frame, item.command, item.current, item.autocontinue,
                              *item.params, int(round(item.lat * 1e7)), int(round(item.lon * 1e7)), float(item.alt),
                              kind)


def item_from_message(msg: Any) -> MissionItem:
    """A received MISSION_ITEM or MISSION_ITEM_INT as a file item (frame 3 family, float degrees).

    MAVProxy puts 1e7 integers inside MISSION_ITEM_INT even with frame 3, so the integer message is always
    scaled; the float message is taken as degrees.
    """
    is_int = msg.get_type() == "MISSION_ITEM_INT"
    scale = 1e-7 if is_int else 1.0
    frame = FLOAT_FRAME.get(msg.frame, msg.frame)
    return MissionItem(int(msg.seq), int(msg.command), int(frame),
                       (float(msg.param1), float(msg.param2), float(msg.param3), float(msg.param4)),
                       float(msg.x) * scale, float(msg.y) * scale, float(msg.z), int(msg.current),
                       int(msg.autocontinue))


FLOWN_COMMANDS = (MAV_CMD_NAV_WAYPOINT, MAV_CMD_DO_CHANGE_SPEED, MAV_CMD_NAV_LOITER_TIME)  # LOITER_TIME: at the surface


FENCE_VERTEX = 5002  # MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION: the only fence item a glider's no-go zones need


def fence_item_result(item: MissionItem, ml: Any) -> int:
    """The MAV_MISSION_RESULT for a fence item: an exclusion polygon's vertex, in a global frame, somewhere."""
    if item.command != FENCE_VERTEX:
        return ml.MAV_MISSION_UNSUPPORTED
    if item.frame not in (0, 3, 5, 6):
        return ml.MAV_MISSION_UNSUPPORTED_FRAME
    if not (math.isfinite(item.params[0]) and 3 <= item.params[0] <= MAX_FENCE_VERTICES):
        return ml.MAV_MISSION_INVALID_PARAM1
    if not (math.isfinite(item.lat) and -90.0 <= item.lat <= 90.0):
        return ml.MAV_MISSION_INVALID_PARAM5_X
    if not (math.isfinite(item.lon) and -180.0 <= item.lon <= 180.0):
        return ml.MAV_MISSION_INVALID_PARAM6_Y
    return ml.MAV_MISSION_ACCEPTED


MAX_FENCE_VERTICES = 10_000


def item_result(item: MissionItem, ml: Any) -> int:
    """The MAV_MISSION_RESULT for an item the vehicle is offered: ACCEPTED, or the precise reason it is not."""
    if item.frame not in ACCEPTED_FRAMES:
        return ml.MAV_MISSION_UNSUPPORTED_FRAME
    if item.command not in FLOWN_COMMANDS:
        return ml.MAV_MISSION_UNSUPPORTED
    if item.current not in (0, 1) or item.autocontinue not in (0, 1):
        return ml.MAV_MISSION_ERROR
    if not all(math.isfinite(v) for v in (item.lat, item.lon)):
        return ml.MAV_MISSION_INVALID_PARAM5_X if not math.isfinite(item.lat) else ml.MAV_MISSION_INVALID_PARAM6_Y
    if not -90.0 <= item.lat <= 90.0:
        return ml.MAV_MISSION_INVALID_PARAM5_X
    if not -180.0 <= item.lon <= 180.0:
        return ml.MAV_MISSION_INVALID_PARAM6_Y
    if not (math.isfinite(item.alt) and -DEEPEST_M <= item.alt <= 1000.0):
        return ml.MAV_MISSION_INVALID_PARAM7
    wrong = param_out_of_range(item)
    if wrong is not None:
        return getattr(ml, f"MAV_MISSION_INVALID_PARAM{wrong[0] + 1}")
    return ml.MAV_MISSION_ACCEPTED if item_problem(item) is None else ml.MAV_MISSION_INVALID
