"""The planning pipeline as a library call: settings in, grid, path and outputs out."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .errors import OptionError
from .ocean.build import Sources
from .ocean.gridmap import GridMap
from .plan import CellPath, NeuralParams, plan_path
from .settings import Endpoint, Settings
from .travel import GlideSettings, Mission, plan_mission


@dataclass(frozen=True)
class PlanResult:
    settings: Settings
    grid: GridMap
    start: tuple[int, int]
    goal: tuple[int, int]
    path: CellPath
    mission: Mission | None  # None when the path cannot be travelled (traditional A* against the current)


def demo_mission() -> Path:
    """The bundled demo: a Kuroshio crossing east of Taiwan on data in the OSCAR v2 and GEBCO layouts."""
    from importlib import resources

    return Path(str(resources.files("glidermission").joinpath("missions/demo.toml")))


def sources(settings: Settings) -> Sources:
    """The real-data inputs of a mission, checked for completeness."""
    missing = [name for name in ("currents", "bathymetry", "bbox") if getattr(settings, name) is None]
    if missing:
        raise OptionError(f"no --{missing[0]} given; real data needs --currents, --bathymetry and --bbox "
                          "(or pass --grid FILE)")
    if settings.time_interp not in ("nearest", "linear"):
        raise OptionError(f"--time-interp must be nearest or linear; got '{settings.time_interp}'")
    if not settings.cell_size_m > 0:
        raise OptionError(f"--cell-size must be a positive number of metres; got {settings.cell_size_m}")
    return Sources(currents=settings.currents, bathymetry=settings.bathymetry, bbox=settings.bbox,
                   cell_size_m=settings.cell_size_m, time=settings.time, time_interp=settings.time_interp,
                   current_depth=settings.current_depth, crs=settings.crs)


def load_environment(settings: Settings) -> GridMap:
    """The GridMap a mission plans in (a grid file or real data), rescaled to the requested current mode."""
    from .ocean.build import build_grid
    from .ocean.gridfile import read_grid

    if settings.grid is not None:
        grid = read_grid(settings.grid)
    elif settings.currents is None and settings.bathymetry is None:
        raise OptionError("no environment given; pass --grid FILE, or --currents, --bathymetry and --bbox, "
                          "or a mission file")
    else:
        grid = build_grid(sources(settings))
    if settings.current_ratio is not None:
        grid = grid.with_current_ratio(settings.current_ratio, settings.speed_mps)
    return grid


def resolve_endpoint(grid: GridMap, endpoint: Endpoint | None, what: str) -> tuple[int, int]:
    """A cell as given, or the water cell nearest to a lat/lon."""
    from .ocean.build import nearest_water_cell

    if endpoint is None:
        raise OptionError(f"no {what} given; pass --{what} LAT,LON or --{what}-cell X,Y")
    if endpoint.cell is not None:
        return endpoint.cell
    return nearest_water_cell(grid, endpoint.latlon[0], endpoint.latlon[1], what)


def neural_params(settings: Settings) -> NeuralParams:
    return NeuralParams(beta=settings.neural_beta, gamma=settings.neural_gamma, v=settings.neural_v,
                        r=settings.neural_r)


def glide_settings(settings: Settings) -> GlideSettings:
    return GlideSettings(speed_mps=settings.speed_mps, max_depth_m=settings.max_depth_m,
                         bottom_clearance_m=settings.bottom_clearance_m, glide_ratio=settings.glide_ratio,
                         min_dive_depth_m=settings.min_dive_depth_m)


def plan(settings: Settings) -> PlanResult:
    """Load the environment and plan the path; raises GlidermissionError on bad input."""
    params = neural_params(settings)
    params.check()
    grid = load_environment(settings)
    start = resolve_endpoint(grid, settings.start, "start")
    goal = resolve_endpoint(grid, settings.goal, "goal")
    glide = glide_settings(settings)
    glide.check()
    path = plan_path(grid, start, goal, settings.speed_mps, settings.algorithm, params)
    mission = plan_mission(grid, path, glide) if path.feasible else None
    return PlanResult(settings=settings, grid=grid, start=start, goal=goal, path=path, mission=mission)


def write_outputs(result: PlanResult, out: Path) -> list[Path]:
    """Write the requested formats into `out`, each atomically; return the files written."""
    from .export.geojson import plan_geojson
    from .export.plan_json import plan_document
    from .export.timing import mission_start
    from .files import write_json

    formats = result.settings.formats
    start = mission_start(result.settings.start_time, result.grid.time)
    written = []
    if "json" in formats:
        write_json(out / "plan.json", plan_document(result, start))
        written.append(out / "plan.json")
    if "geojson" in formats and result.mission is not None and result.mission.waypoints.lat is not None:
        write_json(out / "plan.geojson", plan_geojson(result.mission, start))
        written.append(out / "plan.geojson")
    return written
