"""The two oceans of a simulation: the forecast the plan (and the commander) used, and the truth flown in."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from ..errors import OptionError
from ..ocean.gridmap import GridMap
from ..settings import Settings, parse_current_ratio
from .flow import FlowField
from .planned import PlannedMission


def plan_settings(plan: PlannedMission) -> Settings:
    """The environment settings recorded in plan.json, as the plan was made."""
    i = plan.inputs

    def path(key: str) -> Path | None:
        return None if i.get(key) is None else Path(i[key])

    ratio = i.get("current_ratio")
    return Settings(speed_mps=plan.speed_mps, grid=path("grid"), currents=path("currents"),
                    bathymetry=path("bathymetry"), bbox=None if i.get("bbox") is None else tuple(i["bbox"]),
                    cell_size_m=float(i.get("cell_size_m") or plan.cell_size_m), time=i.get("time"),
                    time_interp=i.get("time_interp") or "nearest", current_depth=i.get("current_depth"),
                    current_ratio=None if ratio is None else parse_current_ratio(ratio), crs=i.get("crs"))


def forecast_grid(plan: PlannedMission) -> GridMap:
    from ..pipeline import load_environment

    return load_environment(plan_settings(plan))


def truth_grid(plan: PlannedMission, forecast: GridMap, overrides: dict, truth_currents: Path | None) -> GridMap:
    """The plan's environment with the given options replaced; a different currents file if asked."""
    from ..pipeline import load_environment

    given = {k: v for k, v in overrides.items() if v is not None}
    if not given and truth_currents is None:
        return forecast
    settings = plan_settings(plan)
    if given.get("grid") is not None or given.get("currents") is not None:
        settings = replace(settings, grid=None, currents=None, bathymetry=None)
    settings = settings.override(**given)
    if truth_currents is not None:
        if settings.grid is not None:
            settings = replace(settings, grid=truth_currents)
        else:  # another file: its own snapshot unless a time is given
            settings = replace(settings, currents=truth_currents, time=given.get("time"))
    truth = load_environment(settings)
    if truth.shape != forecast.shape or abs(truth.cell_size_m - forecast.cell_size_m) > 1e-6:
        raise OptionError(f"the truth environment is a {truth.cols}x{truth.rows} grid of {truth.cell_size_m:g} m "
                          f"but the plan's is {forecast.cols}x{forecast.rows} of {forecast.cell_size_m:g} m; "
                          "give the same box and cell size")
    return truth


def flows(plan: PlannedMission, overrides: dict, truth_currents: Path | None, noise: float, seed: int
          ) -> tuple[FlowField, FlowField]:
    """(forecast, truth) flow fields."""
    forecast = forecast_grid(plan)
    truth = FlowField.from_grid(truth_grid(plan, forecast, overrides, truth_currents))
    if noise < 0:
        raise OptionError(f"--current-noise must be zero or more m/s; got {noise}")
    if noise > 0:
        truth = truth.with_noise(noise, seed)
    return FlowField.from_grid(forecast), truth
