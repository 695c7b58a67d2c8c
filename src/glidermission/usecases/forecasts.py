"""Forecasts for re-planning: each read onto a plan's cells, with when it was issued."""

from __future__ import annotations

import stat
import time
from collections.abc import Callable
from datetime import timedelta
from pathlib import Path

from ..errors import GlidermissionError, OptionError
from ..export.plan_json import PlanPackage
from ..ocean.build import forecast_onto, issue_time
from ..sim.replanner import Forecast
from ..timing import mission_start

SETTLE_S = 2.0  # a file changed more recently than this may still be being written: it waits for a later surfacing


def load_forecast(package: PlanPackage, path: Path) -> Forecast:
    """A forecast on the plan's cells; refused with the file's name when it misses the box or the mission's time."""
    grid = forecast_onto(package.grid, path)
    start = package.start_time
    if grid.series is not None:
        end = mission_start(grid.time, None) + timedelta(seconds=grid.series.end_s)
        if end < start:
            raise OptionError(f"{path}: this forecast ends at {end:%Y-%m-%dT%H:%MZ}, before the mission starts "
                              f"({start:%Y-%m-%dT%H:%MZ}); give forecasts that cover the mission")
    return Forecast(Path(path).name, mission_start(issue_time(path), None), grid)


def plan_forecast(package: PlanPackage) -> Forecast:
    """The plan's own grid: the forecast in force at the start."""
    return Forecast("plan", package.start_time, package.grid)


class ForecastFolder:
    """The forecasts in a folder, read as they appear: a mission at sea must not end because one file is bad, so a
    file that cannot be used is skipped with the reason (and tried again if it changes), and one that may still be
    arriving is left for a later surfacing."""

    def __init__(self, package: PlanPackage, folder: Path, say: Callable[[str], None] = lambda line: None):
        self.package = package
        self.folder = Path(folder)
        self.say = say
        if not self.folder.is_dir():
            raise OptionError(f"--forecast-dir {folder}: no such folder; give the folder new forecasts arrive in")
        self.forecasts = [plan_forecast(package)]
        self.tried: dict[Path, tuple[int, int]] = {}  # size and time of change of each file read or skipped
        self.arriving: set[Path] = set()
        self.scan()

    def scan(self) -> list[Forecast]:
        for path in sorted(self.folder.glob("*.nc")):
            if path.name.startswith("."):
                continue  # hidden: a copy in progress (rsync's, a download's) that is renamed when it is whole
            try:
                st = path.stat()
            except OSError as error:
                self._skip(path, (0, 0), f"cannot be read ({error.strerror})")
                continue
            stamp = (st.st_size, st.st_mtime_ns)
            if self.tried.get(path) == stamp:
                continue
            if not stat.S_ISREG(st.st_mode):  # a device, a pipe or a folder: reading it could block or never end
                self._skip(path, stamp, "not a regular file")
            elif st.st_size == 0 or time.time() - st.st_mtime < SETTLE_S:
                if path not in self.arriving:
                    self.arriving.add(path)
                    self.say(f"  forecast {path.name}: still arriving; read at a later surfacing")
            else:
                self._read(path, stamp)
        return self.forecasts

    def _read(self, path: Path, stamp: tuple[int, int]) -> None:
        try:
            forecast = load_forecast(self.package, path)
        except GlidermissionError as error:
            self._skip(path, stamp, str(error))
            return
        except Exception as error:  # whatever a broken file does to a reader, the mission goes on
            self._skip(path, stamp, f"cannot be read ({type(error).__name__}: {error})")
            return
        self.tried[path] = stamp
        self.arriving.discard(path)
        self.forecasts = [f for f in self.forecasts if f.name != forecast.name]
        self.forecasts.append(forecast)  # a file rewritten in place replaces what was read of it before

    def _skip(self, path: Path, stamp: tuple[int, int], why: str) -> None:
        self.tried[path] = stamp
        self.arriving.discard(path)
        reason = why if why.startswith(str(path)) else f"{path}: {why}"
        self.say(f"  forecast {path.name} skipped, the mission goes on with the last good one: {reason}")
