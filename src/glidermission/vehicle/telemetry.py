"""What the vehicle says while it flies: position, status text, and its own MCAP log of both."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..record.foxglove import INFO, WARNING, command_message, location_fix, log_entry
from ..record.mcap_log import McapLog
from ..sim.commander import Command


class Telemetry:
    """Where the vehicle's state goes while it flies: telemetry.mcap and the link."""
    def __init__(self, mav: Any, log_path: Path | None, echo: Callable[[str], None] | None = None):
        self.mav = mav
        self.text_id = 0  # of the last chunked STATUSTEXT
        self.echo = echo  # the vehicle's console: every status line, with the mission time
        self.log: McapLog | None = None
        if log_path is not None:
            self.log = McapLog(log_path)
            for topic, schema in (("/vehicle/fixes", "foxglove.LocationFix"), ("/vehicle/status", "foxglove.Log"),
                                  ("/vehicle/commands", "glidermission.Command")):
                self.log.topic(topic, schema)

    def status(self, text: str, t_s: float, severity: int = 6, announce: bool = False) -> None:
        """STATUSTEXT (MAV_SEVERITY: 6 info, 3 error) and the same line in the log; `announce`: on the console too
        (missions received, started, finished: a few lines a mission, never one per surfacing or per message).
        A text over 50 bytes goes in chunks of one `id` (MAVLink 2), the last one shorter than 50."""
        data = text.encode()
        chunks = [data[i:i + 50] for i in range(0, len(data), 50)] or [b""]
        ident = 0
        if len(chunks) > 1:
            if len(chunks[-1]) == 50:
                chunks.append(b"")
            self.text_id = self.text_id % 65535 + 1
            ident = self.text_id
        for seq, chunk in enumerate(chunks):
            self.mav.statustext_send(severity, chunk, ident, seq)
        if announce and self.echo is not None:
            hours, rest = divmod(int(t_s), 3600)
            self.echo(f"[T+{hours:02d}:{rest // 60:02d}:{rest % 60:02d}] {text}")
        if self.log is not None:
            ns = int(t_s * 1e9)
            self.log.write("/vehicle/status", ns, log_entry(ns, text, INFO if severity >= 6 else WARNING, "vehicle"))

    def position(self, t_s: float, fix: tuple[float, float], depth: float) -> None:
        """GLOBAL_POSITION_INT and GPS_RAW_INT: under water the last fix stands and depth is negative altitude."""
        lat, lon = fix
        t_ms = int(t_s * 1000) & 0xFFFFFFFF
        self.mav.global_position_int_send(t_ms, int(lat * 1e7), int(lon * 1e7), int(-depth * 1000),
                                          int(-depth * 1000), 0, 0, 0, 65535)
        fix_type = 3 if depth <= 0.0 else 0
        self.mav.gps_raw_int_send(t_ms * 1000, fix_type, int(lat * 1e7), int(lon * 1e7), int(-depth * 1000), 65535,
                                  65535, 0, 65535, 10 if fix_type else 0)

    def vitals(self, t_s: float, heading_deg: float, speed_mps: float, depth: float, climb_mps: float) -> None:
        """SYS_STATUS, BATTERY_STATUS, ATTITUDE and VFR_HUD, at all times (a station shows the vehicle before its
        mission starts): a glider's battery lasts months, so it falls by a percent a day of mission."""
        import math

        remaining = max(0, 100 - int(t_s / 86400.0))
        sensors = 0x20 | 0x40 | 0x20000  # GPS, position, battery (MAV_SYS_STATUS_SENSOR)
        self.mav.sys_status_send(sensors, sensors, sensors, 100, 15000, -1, remaining, 0, 0, 0, 0, 0, 0)
        self.mav.battery_status_send(0, 1, 1, 32767, [15000] + [65535] * 9, -1, -1, -1, remaining)
        yaw = math.radians(heading_deg)
        self.mav.attitude_send(int(t_s * 1000) & 0xFFFFFFFF, 0.0, 0.0, math.atan2(math.sin(yaw), math.cos(yaw)),
                               0.0, 0.0, 0.0)
        self.mav.vfr_hud_send(speed_mps, speed_mps, int(round(heading_deg)) % 360, 0, -depth, climb_mps)

    def surfaced(self, t_s: float, fix: tuple[float, float]) -> None:
        if self.log is not None:
            ns = int(t_s * 1e9)
            self.log.write("/vehicle/fixes", ns, location_fix(ns, fix[0], fix[1]))

    def command(self, t_s: float, cycle: int, command: Command, fix: tuple[float, float]) -> None:
        if self.log is not None:
            ns = int(t_s * 1e9)
            self.log.write("/vehicle/commands", ns, command_message(ns, cycle, command.target, command.heading_deg,
                                                                    command.dive_depth_m, t_s, fix[0], fix[1]))

    def close(self) -> None:
        if self.log is not None:
            self.log.finish()
            self.log = None
