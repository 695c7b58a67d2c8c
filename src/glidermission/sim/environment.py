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


def _spanning(offsets: list[float], horizon: float) -> list[int]:
    """Snapshots from the last at or before the start to the first at or after the horizon, in time order."""
    order = sorted(range(len(offsets)), key=lambda i: offsets[i])
    first = max((i for i in order if offsets[i] <= 0.0), key=lambda i: offsets[i], default=order[0])
    last = min((i for i in order if offsets[i] >= horizon), key=lambda i: offsets[i], default=order[-1])
    return [i for i in order if offsets[first] <= offsets[i] <= offsets[last]]


def truth_flow(plan: PlannedMission, forecast: GridMap, overrides: dict, truth_currents: Path | None,
               depths: list[float] | None) -> FlowField:
    """The truth in time and depth: every snapshot of its currents file that a mission of up to three planned
    durations meets (unless --time pins one), at each of `depths` (else the plan's current depth)."""
    from ..export.timing import mission_start
    from ..ocean.currents import snapshot_times

    settings = plan_settings(plan).override(**{k: v for k, v in overrides.items() if v is not None})
    source = truth_currents or (settings.currents if settings.grid is None else None)
    times = snapshot_times(source) if source is not None and overrides.get("time") is None else []
    start = mission_start(plan.start_time, None)
    offsets = [(mission_start(t, None) - start).total_seconds() for t in times]
    chosen = _spanning(offsets, 3.0 * plan.travel_time_s) if len(times) > 1 else []
    if len(chosen) <= 1 and not depths:
        return FlowField.from_grid(truth_grid(plan, forecast, overrides, truth_currents))
    snapshots = [times[i] for i in chosen] if len(chosen) > 1 else [None]
    grids = []
    for when in snapshots:
        for level in depths or [None]:
            extra = {"time": when, "current_depth": None if level is None else f"{level:g}"}
            grids.append(truth_grid(plan, forecast, {**overrides, **extra}, truth_currents))
    return FlowField.from_grids(grids, times_s=[offsets[i] for i in chosen] if len(chosen) > 1 else [0.0],
                                depths_m=[float(d) for d in depths] if depths else [0.0])


def flows(plan: PlannedMission, overrides: dict, truth_currents: Path | None, noise: float, seed: int,
          depths: list[float] | None = None) -> tuple[FlowField, FlowField]:
    """(forecast, truth) flow fields."""
    forecast = forecast_grid(plan)
    truth = truth_flow(plan, forecast, overrides, truth_currents, depths)
    if noise < 0:
        raise OptionError(f"--current-noise must be zero or more m/s; got {noise}")
    if noise > 0:
        truth = truth.with_noise(noise, seed)
    return FlowField.from_grid(forecast), truth
