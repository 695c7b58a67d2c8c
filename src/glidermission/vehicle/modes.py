"""The vehicle's identity and modes on MAVLink: a submarine with a generic autopilot whose custom mode follows PX4's
layout (main mode in bits 16-23, sub mode in 24-31), the layout MAVSDK drives for an autopilot it does not know as
ArduPilot. MAVSDK cannot set ArduSub's modes at all ("Cannot translate flight mode to ArduPilot mode, for
MAV_TYPE: 12"), so claiming ArduPilot would leave its start_mission() broken."""

from __future__ import annotations

MAIN_AUTO = 4
SUB_READY, SUB_LOITER, SUB_MISSION = 1, 3, 4
NAMES = {SUB_READY: "ready", SUB_LOITER: "hold", SUB_MISSION: "mission"}


def custom_mode(sub: int, main: int = MAIN_AUTO) -> int:
    """HEARTBEAT.custom_mode of a mode."""
    return (main << 16) | (sub << 24)


def decoded(mode: int) -> tuple[int, int]:
    """(main, sub) of a custom_mode."""
    return (mode >> 16) & 0xFF, (mode >> 24) & 0xFF
