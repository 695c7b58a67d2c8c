"""The planning pipeline as a library call: settings in, grid, path and outputs out."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .errors import OptionError
from .ocean.gridmap import GridMap
from .plan import CellPath, NeuralParams, plan_path
from .settings import Endpoint, Settings


@dataclass(frozen=True)
class PlanResult:
    settings: Settings
    grid: GridMap
    start: tuple[int, int]
    goal: tuple[int, int]
    path: CellPath


def load_environment(settings: Settings) -> GridMap:
    """The GridMap a mission plans in: a native grid file, rescaled to the requested current mode."""
    from .ocean.gridfile import read_grid

    if settings.grid is None:
        raise OptionError("no environment given; pass --grid FILE (a grid-map NetCDF file) or a mission file")
    grid = read_grid(settings.grid)
    if settings.current_ratio is not None:
        grid = grid.with_current_ratio(settings.current_ratio, settings.speed_mps)
    return grid


def resolve_endpoint(grid: GridMap, endpoint: Endpoint | None, what: str) -> tuple[int, int]:
    if endpoint is None or endpoint.cell is None:
        raise OptionError(f"no {what} given; pass --{what}-cell X,Y")
    return endpoint.cell


def neural_params(settings: Settings) -> NeuralParams:
    return NeuralParams(beta=settings.neural_beta, gamma=settings.neural_gamma, v=settings.neural_v,
                        r=settings.neural_r)


def plan(settings: Settings) -> PlanResult:
    """Load the environment and plan the path; raises GlidermissionError on bad input."""
    params = neural_params(settings)
    params.check()
    grid = load_environment(settings)
    start = resolve_endpoint(grid, settings.start, "start")
    goal = resolve_endpoint(grid, settings.goal, "goal")
    path = plan_path(grid, start, goal, settings.speed_mps, settings.algorithm, params)
    return PlanResult(settings=settings, grid=grid, start=start, goal=goal, path=path)


def write_outputs(result: PlanResult, out: Path) -> list[Path]:
    """Write the requested formats into `out`, each atomically; return the files written."""
    from .export.plan_json import plan_document
    from .files import write_json

    written = []
    if "json" in result.settings.formats:
        target = out / "plan.json"
        write_json(target, plan_document(result))
        written.append(target)
    return written
