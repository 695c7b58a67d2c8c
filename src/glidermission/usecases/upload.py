"""`upload` as a library call: a mission to a vehicle over MAVLink, verified item by item, optionally started and
followed to its end (re-planning at the surface with the forecasts that arrive in a folder)."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import OptionError
from .flying import Uploaded, fence_verified, surfacings, upload_verified


@dataclass(frozen=True)
class UploadRequest:
    """What to upload where, and what to do once the vehicle holds it."""

    mission: Path  # a plan folder, mission.waypoints or mission.plan
    to: str = "udpout:127.0.0.1:14550"
    key: bytes | None = None
    start: bool = False
    monitor: bool = False  # follow it to its end (implies start)
    record: Path | None = None  # telemetry.mcap of a followed mission (default: beside the mission)
    timeout_s: float = 10.0  # for the vehicle's heartbeat
    deadline_s: float | None = None  # for the upload and its read-back (default: link.protocol.upload_deadline)
    forecast_dir: Path | None = None  # re-plan at the surface with the forecasts that arrive here

    @property
    def telemetry(self) -> Path:
        """Where a followed mission's telemetry is recorded."""
        return self.record or (self.mission if self.mission.is_dir() else self.mission.parent) / "telemetry.mcap"


def upload_request(mission: Path, given: dict[tuple[str, str], Any]) -> UploadRequest:
    """The request of the command line (usecases.flags: UPLOAD and SIGNING)."""
    from ..link.mavconn import signing_key
    from .flags import section

    return _request(mission, signing_key(**section(given, "link")), **section(given, "upload"))


def _request(mission: Path, key: bytes | None, replan: bool = False, forecast_dir: Path | None = None,
             **options: Any) -> UploadRequest:
    if replan and forecast_dir is None:
        raise OptionError("--replan needs --monitor, --forecast-dir DIR and a plan folder (not a mission file)")
    return UploadRequest(mission=mission, key=key, forecast_dir=forecast_dir if replan else None, **options)


@dataclass(frozen=True)
class Flown:
    """What came of an upload: the verified upload, and for a followed mission the vehicle's last word and the
    re-plans made on the way."""

    uploaded: Uploaded
    cycles: int
    started: bool
    last_word: str | None = None
    replans: int | None = None

    @property
    def failed(self) -> bool:
        """A followed mission that did not complete."""
        return self.last_word is not None and not self.last_word.startswith("mission complete")


@dataclass(frozen=True)
class UploadEvents:
    """What a long upload says while it runs: items sent, the mission started and followed, each report."""

    progress: Callable[[int, int], None] = lambda done, total: None
    uploaded: Callable[[Uploaded, int], None] = lambda done, cycles: None
    started: Callable[[], None] = lambda: None
    following: Callable[[int, Path], None] = lambda cycles, telemetry: None
    report: Callable[[int, int, str], None] = lambda reached, total, text: None
    say: Callable[[str], None] = lambda text: None


def upload(request: UploadRequest, events: UploadEvents = UploadEvents()) -> Flown:
    """Upload, read back and compare; start and follow when asked; raise GlidermissionError on bad input."""
    from ..export.mission_files import read_mission_file
    from ..link.client import GroundStation
    from ..link.follow import monitor as follow
    from ..link.mavconn import link_kind
    from ..link.protocol import upload_deadline
    from ..record.telemetry_log import TelemetryLog

    link_kind(request.to, "station")
    if request.forecast_dir is not None and (not request.monitor or not request.mission.is_dir()):
        raise OptionError("--replan needs --monitor, --forecast-dir DIR and a plan folder (not a mission file)")
    items = read_mission_file(request.mission)
    seconds = upload_deadline(len(items)) if request.deadline_s is None else request.deadline_s
    if not seconds > 0:
        raise OptionError(f"--deadline must be a positive number of seconds; got {request.deadline_s}")
    package, zones = None, ()
    if request.forecast_dir is not None:
        from ..export.plan_json import read_plan_package

        package = read_plan_package(request.mission)
        zones = package.zones
    elif request.mission.is_dir():  # a plan folder: its no-go zones go too, as the vehicle's fence
        from ..export.constraints_json import plan_zones
        from ..export.plan_json import plan_json_path

        zones = plan_zones(plan_json_path(request.mission))
    elif request.mission.suffix == ".plan":  # QGroundControl's: its geoFence's exclusion polygons
        from ..export.mission_files import read_plan_zones

        zones = read_plan_zones(request.mission)
    cycles = surfacings(items)
    gs = GroundStation(request.to, request.key)
    try:
        gs.wait_vehicle(request.timeout_s)
        gs.deadline = (time.monotonic() + seconds, f"the upload of {len(items)} items and its read-back")
        done = upload_verified(gs, items, events.progress)
        gs.deadline = None
        events.uploaded(done, cycles)
        if zones:
            events.say(fence_verified(gs, zones))
        started = request.start or request.monitor
        if started:
            gs.start()
            events.started()
        if not request.monitor:
            return Flown(done, cycles, started)
        events.following(cycles, request.telemetry)
        replanner = None
        with TelemetryLog(request.telemetry) as sink:
            if request.forecast_dir is not None:
                from .flying import OnlineReplanner

                def say(line: str) -> None:  # the station's words, on the terminal and in the recording
                    events.say(line)
                    sink.station(time.time_ns(), line.strip())

                replanner = OnlineReplanner(package, request.forecast_dir, gs, say)
            last = follow(gs, cycles, sink, events.report, on_surfacing=replanner)
        return Flown(done, cycles, True, last, None if replanner is None else replanner.replans)
    finally:
        gs.close()
