"""telemetry.mcap: what a ground station heard from a flying vehicle, for Foxglove."""

from __future__ import annotations

from pathlib import Path

from .foxglove import INFO, WARNING, location_fix, log_entry
from .mcap_log import McapLog


class TelemetryLog:
    """The vehicle's positions and words as they come, into an MCAP file finished on leaving the `with`."""

    def __init__(self, path: Path):
        self.log = McapLog(path)
        self.log.topic("/vehicle/position", "foxglove.LocationFix")
        self.log.topic("/vehicle/status", "foxglove.Log")
        self.log.topic("/station/log", "foxglove.Log")

    def position(self, ns: int, lat: float, lon: float, altitude_m: float) -> None:
        """A GLOBAL_POSITION_INT as a foxglove.LocationFix."""
        self.log.write("/vehicle/position", ns, location_fix(ns, lat, lon, altitude_m))

    def status(self, ns: int, text: str, warning: bool) -> None:
        """A STATUSTEXT as a foxglove.Log."""
        self.log.write("/vehicle/status", ns, log_entry(ns, text, WARNING if warning else INFO, "vehicle"))

    def station(self, ns: int, text: str) -> None:
        """What the ground station itself did (re-plans, forecasts read or skipped) as a foxglove.Log."""
        self.log.write("/station/log", ns, log_entry(ns, text, INFO, "station"))

    def __enter__(self) -> TelemetryLog:
        return self

    def __exit__(self, *exc: object) -> None:
        self.log.finish()
