"""The planning pipeline as a library call: settings in, grid, path and outputs out."""

from __future__ import annotations

from collections.abc import Callable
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


def _silent(stage: str) -> None:
    return None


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


def plan(settings: Settings, progress: Callable[[str], None] = _silent) -> PlanResult:
    """Load the environment and plan the path; raises GlidermissionError on bad input."""
    params = neural_params(settings)
    params.check()
    glide = glide_settings(settings)
    glide.check()
    progress("reading the environment")
    grid = load_environment(settings)
    start = resolve_endpoint(grid, settings.start, "start")
    goal = resolve_endpoint(grid, settings.goal, "goal")
    progress(f"planning on {grid.cols}x{grid.rows} cells with {settings.algorithm}")
    path = plan_path(grid, start, goal, settings.speed_mps, settings.algorithm, params)
    progress("cutting the path into glide cycles")
    mission = plan_mission(grid, path, glide) if path.feasible else None
    return PlanResult(settings=settings, grid=grid, start=start, goal=goal, path=path, mission=mission)


def write_outputs(result: PlanResult, out: Path, progress: Callable[[str], None] = _silent) -> list[Path]:
    """Write the requested formats into `out`, each to a temporary name renamed on success."""
    from .export.geojson import plan_geojson
    from .export.plan_json import plan_document
    from .export.timing import mission_start
    from .files import dumps, write_all

    formats = result.settings.formats
    start = mission_start(result.settings.start_time, result.grid.time)
    mission = result.mission
    jobs: list[tuple[str, Callable[[Path], None]]] = []
    if "json" in formats:
        text = dumps(plan_document(result, start)) + "\n"
        jobs.append(("plan.json", lambda p: p.write_text(text, encoding="utf-8")))
    if _why_no_mission_outputs(result) is None:
        geojson = plan_geojson(mission, start)
        if "geojson" in formats:
            jobs.append(("plan.geojson", lambda p: p.write_text(dumps(geojson) + "\n", encoding="utf-8")))
        if "waypoints" in formats or "plan" in formats:
            from .export.mavlink_items import mission_items
            from .export.mission_files import plan_file, waypoints_text

            items = mission_items(mission)
            if "waypoints" in formats:
                jobs.append(("mission.waypoints", lambda p: p.write_text(waypoints_text(items), encoding="utf-8")))
            if "plan" in formats:
                plan = dumps(plan_file(items, mission.glide.speed_mps)) + "\n"
                jobs.append(("mission.plan", lambda p: p.write_text(plan, encoding="utf-8")))
        if "mcap" in formats:
            from .record.plan_mcap import write_plan_mcap

            jobs.append(("plan.mcap", lambda p: write_plan_mcap(result, start, geojson, p)))
        if "rrd" in formats:
            from .record.plan_rrd import write_plan_rrd

            jobs.append(("plan.rrd", lambda p: write_plan_rrd(result, p)))
    progress(f"writing {', '.join(name for name, _ in jobs)}")
    return write_all(out, jobs)


MISSION_FORMATS = ("geojson", "waypoints", "plan", "mcap", "rrd")  # they need waypoints with lat/lon


def _why_no_mission_outputs(result: PlanResult) -> str | None:
    if result.mission is None:
        return "the path cannot be travelled, so it has no mission"
    if result.mission.waypoints.lat is None:
        return "the grid has no crs, so waypoints have no latitude/longitude"
    return None


def skipped_formats(result: PlanResult) -> list[str]:
    """Requested outputs that this plan cannot have, and why (printed by the CLI)."""
    wanted = [f for f in result.settings.formats if f in MISSION_FORMATS]
    reason = _why_no_mission_outputs(result)
    return [f"{', '.join(wanted)}: {reason}"] if wanted and reason else []
