"""The command line's shared option groups: each option once, mapped onto its (section, key) of the mission spec.

`with_options(*groups)` adds a group's options to a typer command and hands the command the values given, as
{(section, key): value}, for usecases.spec.resolve (command line over mission file).
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from ..usecases.outputs import DEFAULT, ON_REQUEST


@dataclass(frozen=True)
class Option:
    """One command-line option and the (section, key) of the mission spec it sets."""
    flag: str
    section: str
    key: str
    kind: type
    help: str
    parse: Callable[[Any, str], Any] | None = None  # text → value, with the flag for messages

    @property
    def metavar(self) -> str | None:
        return METAVARS.get(self.flag)

    @property
    def param(self) -> str:
        return self.flag.lstrip("-").replace("-", "_")


METAVARS = {"--grid": "FILE", "--currents": "FILE|PATTERN", "--bathymetry": "FILE", "--bbox": "W,S,E,N",
            "--cell-size": "M", "--time": "TIME[/END]", "--time-interp": "nearest|linear",
            "--current-depth": "M|mean:M",
            "--crs": "CRS", "--current-ratio": "R|strong|middle|weak", "--start": "LAT,LON", "--goal": "LAT,LON",
            "--start-cell": "X,Y", "--goal-cell": "X,Y", "--depart-window": "START/END", "--depart-step": "DURATION",
            "--speed": "M/S", "--max-depth": "M", "--bottom-clearance": "M", "--glide-ratio": "H/F",
            "--min-dive-depth": "M", "--glide-frame": "water|ground", "--algorithm": "astar|neural|astar-distance",
            "--neighbours": "8|16|32", "--neural-gamma": "G", "--neural-beta": "B", "--neural-schedule": "sweep|paper",
            "--out": "DIR", "--fill-currents": "nearest|zero|none", "--fill-distance": "M",
            "--bathymetry-var": "NAME", "--bathymetry-positive": "up|down", "--currents-var": "U,V",
            "--snap-distance": "M",
            "--formats": "LIST", "--start-time": "TIME"}


def _spec(name: str) -> Callable[[Any, str], Any]:
    """A parser of usecases.spec, imported when a value needs it (the CLI starts fast)."""

    def parse(value: Any, flag: str) -> Any:
        from ..usecases import spec

        return getattr(spec, name)(value, flag)

    return parse


VEHICLE = (
    Option("--speed", "vehicle", "speed_mps", float, "Still-water speed Vg, m/s (default 0.3)."),
    Option("--max-depth", "vehicle", "max_depth_m", float, "Deepest dive the vehicle allows (λ), m (default 1000)."),
    Option("--bottom-clearance", "vehicle", "bottom_clearance_m", float, "Water kept under each dive, m (default 10)."),
    Option("--glide-ratio", "vehicle", "glide_ratio", float, "Dive depth over the horizontal length of a cycle "
           "(default 0.2)."),
    Option("--min-dive-depth", "vehicle", "min_dive_depth_m", float, "Shallowest dive worth gliding, m (default 10)."),
    Option("--glide-frame", "vehicle", "glide_frame", str, "water (default: h/f through the water at a fixed pitch, "
           "as a glider flies) or ground (the paper's rule: h/f over the ground)."),
)
ENVIRONMENT = (
    Option("--grid", "environment", "grid", Path, "Grid-map NetCDF file (see the README)."),
    Option("--currents", "environment", "currents", Path, "Currents NetCDF (OSCAR, Copernicus, HYCOM, CF)."),
    Option("--bathymetry", "environment", "bathymetry", Path, "Bathymetry NetCDF (GEBCO, ETOPO, CF depth)."),
    Option("--bbox", "environment", "bbox", str, "W,S,E,N in degrees (any longitude convention).", _spec("parse_bbox")),
    Option("--cell-size", "environment", "cell_size_m", float, "Grid cell size, m (default 1000)."),
    Option("--time", "environment", "time", str, "ISO 8601 time of the current snapshot (default: the first)."),
    Option("--time-interp", "environment", "time_interp", str, "nearest (default) or linear."),
    Option("--current-depth", "environment", "current_depth", str,
           "Current at M metres, or mean:M (average 0..M m); default the surface."),
    Option("--crs", "environment", "crs", str, "Metric CRS (default: azimuthal equidistant on the box)."),
    Option("--fill-currents", "environment", "fill_currents", str, "Water where the currents product has no value "
           "(its coastal gap): nearest (default: the nearest value), zero, or none (not entered).",
           _spec("parse_fill")),
    Option("--fill-distance", "environment", "fill_distance_m", float, "How far from the nearest value the gap is "
           "filled, m (default 50000)."),
    Option("--bathymetry-var", "environment", "bathymetry_var", str, "The bathymetry variable, when the file's names "
           "and attributes do not say (e.g. ROSE in NOAA's ETOPO5)."),
    Option("--bathymetry-positive", "environment", "bathymetry_positive", str, "up (heights, negative under the sea) "
           "or down (depths), when the file does not say.", _spec("parse_positive")),
    Option("--currents-var", "environment", "currents_var", str, "The eastward and northward velocity variables, "
           "when the file's names and attributes do not say.", _spec("parse_var_pair")),
    Option("--time-varying", "environment", "time_varying", bool, "Plan through every snapshot of the currents from "
           "the mission start on (--time START/END bounds the window)."),
    Option("--current-ratio", "environment", "current_ratio", str,
           "Rescale currents to max|Vc| = R·Vg; or strong (2.5), middle (1.5), weak (0.5).",
           _spec("parse_current_ratio")),
)
ROUTE = (
    Option("--start", "route", "start", str, "Start LAT,LON (snapped to the nearest glidable cell).",
           _spec("parse_latlon")),
    Option("--goal", "route", "goal", str, "Goal LAT,LON (snapped to the nearest glidable cell).",
           _spec("parse_latlon")),
    Option("--start-cell", "route", "start", str, "Start cell X,Y (0-based column,row).", _spec("parse_cell")),
    Option("--goal-cell", "route", "goal", str, "Goal cell X,Y (0-based column,row).", _spec("parse_cell")),
    Option("--snap-distance", "route", "snap_distance_m", float, "How far a start or goal on land or in water too "
           "shallow to glide is moved to the nearest glidable cell, m (default 5000)."),
    Option("--depart-window", "route", "depart_window", str, "START/END (ISO 8601): plan every departure in it and "
           "keep the earliest arrival (time-varying currents)."),
    Option("--depart-step", "route", "depart_step", str, "Step between departures of --depart-window, e.g. 6h "
           "(default), 30m, 1d."),
)
PLANNER = (
    Option("--algorithm", "planner", "algorithm", str, "astar (default) | neural | astar-distance."),
    Option("--neighbours", "planner", "neighbours", int, "Moves per cell: 8 (default, the paper's model), 16 or 32 "
           "(any heading, the piecewise model)."),
    Option("--neural-gamma", "planner", "neural_gamma", float, "Neural grid γ (weights exp(-γ·t)); default 0.0005."),
    Option("--neural-beta", "planner", "neural_beta", float, "Neural grid β of g, in (0, 1]; default 1."),
    Option("--neural-schedule", "planner", "neural_schedule", str, "sweep (default: Gauss-Seidel sweeps) or paper "
           "(the paper's synchronous update); the same optimum."),
)
OUTPUT = (
    Option("--out", "output", "dir", Path, "Output folder (default: out)."),
    Option("--formats", "output", "formats", str, f"Comma-separated outputs: {', '.join(DEFAULT)} (the default), and "
           f"on request {', '.join(ON_REQUEST)} (glider mission files; need a grid with a crs).",
           _spec("parse_formats")),
    Option("--start-time", "output", "start_time", str, "Mission start, ISO 8601 UTC (default: the currents' time)."),
)


def with_options(*groups: tuple[Option, ...]) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Add the groups' options to a command, which receives them as `given` = {(section, key): value}."""
    options = [opt for group in groups for opt in group]

    def decorate(command: Callable[..., Any]) -> Callable[..., Any]:
        signature = inspect.signature(command, eval_str=True)
        own = [p for p in signature.parameters.values() if p.name != "given"]
        added = [inspect.Parameter(opt.param, inspect.Parameter.KEYWORD_ONLY, default=None,
                                   annotation=Annotated[Optional[opt.kind], typer.Option(opt.flag, help=opt.help,
                                                                                       metavar=opt.metavar)])
                 for opt in options]

        @functools.wraps(command)
        def wrapper(**kwargs: Any) -> Any:
            given: dict[tuple[str, str], Any] = {}
            for opt in options:
                value = kwargs.pop(opt.param)
                if value is not None:
                    given[(opt.section, opt.key)] = opt.parse(value, opt.flag) if opt.parse else value
            return command(**kwargs, given=given)

        wrapper.__signature__ = signature.replace(parameters=own + added)  # type: ignore[attr-defined]
        wrapper.__annotations__ = {}
        return wrapper

    return decorate
