"""Forecasts for re-planning: each read onto a plan's cells, with when it was issued."""

from __future__ import annotations

from datetime import timedelta
from pathlib import Path

from ..errors import OptionError
from ..export.plan_json import PlanPackage
from ..ocean.build import forecast_onto, issue_time
from ..sim.replanner import Forecast
from ..timing import mission_start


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
    """The forecasts in a folder, read as they appear (a file is read once, when first seen)."""

    def __init__(self, package: PlanPackage, folder: Path):
        self.package = package
        self.folder = Path(folder)
        if not self.folder.is_dir():
            raise OptionError(f"--forecast-dir {folder}: no such folder; give the folder new forecasts arrive in")
        self.forecasts = [plan_forecast(package)]
        self.seen: set[Path] = set()
        self.scan()

    def scan(self) -> list[Forecast]:
        for path in sorted(self.folder.glob("*.nc")):
            if path not in self.seen:
                self.seen.add(path)
                self.forecasts.append(load_forecast(self.package, path))
        return self.forecasts
