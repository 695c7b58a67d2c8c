"""Flying over MAVLink: the simulated vehicle's world and settings, and the ground station's upload."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import OptionError
from ..export.mavlink_items import MAV_CMD_NAV_WAYPOINT, MissionItem
from ..export.plan_json import read_plan_package
from ..ocean.build import load_environment
from ..ocean.gridmap import GridMap
from ..travel.mission import GlideSettings
from .spec import MissionSpec, mission_spec, resolve


def vehicle_world(plan_dir: Path | None, given: dict[tuple[str, str], Any]
                  ) -> tuple[GridMap, GlideSettings, tuple[float, float] | None]:
    """Where a simulated vehicle flies, how it glides and where it is deployed: a plan folder's own grid, vehicle
    settings and start, or the environment and vehicle options given (the bundled demo's sea when none is; no
    deployment position), options winning; currents that change in time change for the vehicle too, unless
    --one-snapshot."""
    if plan_dir is not None:
        package = read_plan_package(plan_dir)
        spec = resolve(MissionSpec(vehicle=package.vehicle), {k: v for k, v in given.items() if k[0] == "vehicle"})
        w = None if package.mission is None else package.mission.waypoints
        start = None if w is None or w.lat is None else (float(w.lat[0]), float(w.lon[0]))
        return package.grid, spec.vehicle, start
    spec = mission_spec(None, {("environment", "time_varying"): True, **given})  # the sea as it changes
    spec.vehicle.check()
    return load_environment(spec.environment, spec.vehicle.speed_mps, spec.vehicle.min_water_m), spec.vehicle, None


@dataclass(frozen=True)
class GliderRequest:
    """A simulated glider to serve: where it listens, the sea it flies in, how, and for how long."""

    listen: str
    world: GridMap
    glide: GlideSettings
    speedup: float = 1.0
    key: bytes | None = None
    log: Path | None = None
    mode: str = "closed-loop"
    duration_s: float | None = None  # wall-clock seconds to serve (default: until stopped)
    surface_wait_s: float = 0.0
    position: tuple[float, float] | None = None  # where it is deployed: the plan's start (default: mid-sea)


def glider_request(given: dict[tuple[str, str], Any]) -> GliderRequest:
    """The request of the command line (usecases.flags: GLIDER, SIGNING and the environment and vehicle options)."""
    from ..link.mavconn import signing_key
    from .flags import section

    return _glider(given, signing_key(**section(given, "link")), **section(given, "glider"))


def _glider(given: dict[tuple[str, str], Any], key: bytes | None, listen: str = "udpin:127.0.0.1:14550",
            plan: Path | None = None, speedup: float = 1.0, mode: str = "closed-loop", surface_wait_s: float = 0.0,
            **options: Any) -> GliderRequest:
    from ..link.mavconn import link_kind
    from ..vehicle.flight import MODES

    link_kind(listen, "vehicle")
    if not speedup > 0:
        raise OptionError(f"--speedup must be positive; got {speedup}")
    if mode not in MODES:
        raise OptionError(f"--mode must be closed-loop or open-loop; got '{mode}'")
    if not surface_wait_s >= 0:
        raise OptionError(f"--surface-wait must be zero or more seconds; got {surface_wait_s}")
    if plan is not None and any(k[0] == "environment" for k in given):
        raise OptionError("--plan brings its own grid; leave out --grid, --currents and the other environment options")
    world, glide, position = vehicle_world(plan, given)  # the plan folder read once
    return GliderRequest(listen, world, glide, speedup=speedup, key=key, mode=mode, surface_wait_s=surface_wait_s,
                         position=position, **options)


def simulated_glider(request: GliderRequest, echo: Callable[[str], None] | None = None) -> Any:
    """The vehicle of the request, listening (vehicle.glider.SimulatedGlider)."""
    from ..vehicle.glider import SimulatedGlider

    return SimulatedGlider(request.listen, request.world, request.glide, speedup=request.speedup, key=request.key,
                           log_path=request.log, mode=request.mode, surface_wait=request.surface_wait_s, echo=echo,
                           position=request.position)


def surfacings(items: list[MissionItem]) -> int:
    """Surfacings in a mission: its waypoints at the surface after home (each V's end under the paper's rule; with
    a surfacing schedule the yos' tops lie underwater)."""
    return sum(1 for it in items[1:] if it.command == MAV_CMD_NAV_WAYPOINT and it.alt == 0)


@dataclass(frozen=True)
class Uploaded:
    """A verified upload: how many items and how long it took."""
    items: int
    seconds: float


def upload_verified(station: Any, items: list[MissionItem],
                    progress: Callable[[int, int], None] | None = None) -> Uploaded:
    """Upload, read back and compare item by item: the vehicle must hold exactly the mission."""
    from ..link.client import verify

    began = time.perf_counter()
    station.upload(items, progress)
    verify(items, station.download(len(items)))
    return Uploaded(items=len(items), seconds=time.perf_counter() - began)


def fence_verified(station: Any, zones: tuple) -> str:
    """The no-go zones as the vehicle's geofence (MAVLink mission type FENCE), uploaded, read back and compared."""
    from ..export.fence_items import MAV_MISSION_TYPE_FENCE, fence_items, fence_polygons
    from ..link.client import verify

    fence = fence_items(zones)
    station.upload(fence, kind=MAV_MISSION_TYPE_FENCE)
    verify(fence, station.download(len(fence), kind=MAV_MISSION_TYPE_FENCE))
    return f"  fence: {len(fence_polygons(fence))} exclusion polygons ({len(fence)} vertices) uploaded and verified"


class OnlineReplanner:
    """The ground station's re-planning: at each surfacing fix, the newest forecast issued by then from a folder;
    when it is newer than the one in use, a new mission from the fix is uploaded, verified and made current while
    the vehicle waits at the surface (the vehicle keeps the old mission until the new one is complete)."""

    def __init__(self, package: Any, folder: Path, station: Any, say: Callable[[str], None]):
        from .forecasts import ForecastFolder

        self.package = package
        self.folder = ForecastFolder(package, folder, say)
        self.station = station
        self.say = say
        self.current = self.folder.forecasts[0]
        self.replans = 0
        self.stops = tuple(package.stops[1:])  # the via points still ahead, then the goal

    def __call__(self, fix: tuple[float, float], t: float) -> int | None:
        """At a surfacing fix: hold the vehicle there while the forecasts are read and, with a newer one, the
        mission is re-planned, uploaded and made current; then let it dive on. The new mission's surfacings, or
        None when the mission stands."""
        if not self.station.hold(True):  # it has dived on already: the next surfacing will do
            return None
        try:
            return self._replan(fix, t)
        finally:
            self.station.hold(False)

    def _replan(self, fix: tuple[float, float], t: float) -> int | None:
        from ..export.mavlink_items import mission_items
        from ..ocean.geo import Projection
        from ..sim.replanner import ahead, newest, replan_from

        p = self.package
        x, y = Projection(p.grid.crs).forward([fix[1]], [fix[0]])
        here = (float(x[0]), float(y[0]))
        self.stops = ahead(self.stops, p.grid, here)
        forecast = newest(self.folder.scan(), self.package.start_time, t)
        if forecast is self.current:
            return None
        replan = replan_from(forecast, p.start_time, t, here, self.stops, p.planner, p.vehicle)
        if replan.mission is None:
            self.say(f"  re-plan with {forecast.name} at {t / 3600:.1f} h: none ({replan.reason})")
            self.current = forecast
            return None
        items = mission_items(replan.mission)
        done = upload_verified(self.station, items)
        self.station.set_current(1)
        self.current = forecast
        self.replans += 1
        self.say(f"  re-planned with {forecast.name} at {t / 3600:.1f} h: {len(items)} items uploaded and verified in "
                 f"{done.seconds:.2f} s, {replan.travel_time_s / 3600:.1f} h to go")
        return surfacings(items)
