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
        self.echo = echo  # the vehicle's console: every status line, with the mission time
        self.log: McapLog | None = None
        if log_path is not None:
            self.log = McapLog(log_path)
            for topic, schema in (("/vehicle/fixes", "foxglove.LocationFix"), ("/vehicle/status", "foxglove.Log"),
                                  ("/vehicle/commands", "glidermission.Command")):
                self.log.topic(topic, schema)

    def status(self, text: str, t_s: float, severity: int = 6, announce: bool = False) -> None:
        """STATUSTEXT (MAV_SEVERITY: 6 info, 3 error) and the same line in the log; `announce`: on the console too
        (missions received, started, finished: a few lines a mission, never one per surfacing or per message)."""
        self.mav.statustext_send(severity, text[:50].encode())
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
