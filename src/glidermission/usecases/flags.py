"""Every command-line option once: its flag, help, and the (section, key) it sets.

The mission sections (vehicle, environment, route, planner, output) are the mission file's keys, resolved by
usecases.spec (command line over mission file); the other sections are the requests of simulate, vehicle, upload,
ensemble and export, built from them by their use cases. The command line adds them to its commands as they are.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .outputs import DEFAULT, ON_REQUEST


@dataclass(frozen=True)
class Flag:
    """One command-line option and the (section, key) it sets: of the mission spec, or of a command's request."""
    flag: str
    section: str
    key: str
    kind: type
    help: str
    parse: Callable[[Any, str], Any] | None = None  # text → value, with the flag for messages
    shown: str | None = None  # the metavar, where METAVARS does not give it

    @property
    def metavar(self) -> str | None:
        """What --help shows for the value."""
        return self.shown or METAVARS.get(self.flag)

    @property
    def param(self) -> str:
        """The flag as a Python name."""
        return self.flag.lstrip("-").replace("-", "_")


METAVARS = {"--grid": "FILE", "--currents": "FILE|PATTERN", "--bathymetry": "FILE", "--bbox": "W,S,E,N",
            "--cell-size": "M", "--time": "TIME[/END]", "--time-interp": "nearest|linear",
            "--current-depth": "M|mean:M",
            "--crs": "CRS", "--current-ratio": "R|strong|middle|weak", "--start": "LAT,LON", "--goal": "LAT,LON",
            "--start-cell": "X,Y", "--goal-cell": "X,Y", "--depart-window": "START/END", "--depart-step": "DURATION",
            "--speed": "M/S", "--max-depth": "M", "--bottom-clearance": "M", "--glide-ratio": "H/F",
            "--min-dive-depth": "M", "--glide-frame": "water|ground",
            "--algorithm": "astar|neural|astar-distance|levelset", "--neighbours": "8|16|32", "--refine": "on|off",
            "--coarse-to-fine": "auto|on|off",
            "--neural-gamma": "G", "--neural-beta": "B", "--neural-schedule": "sweep|paper",
            "--out": "DIR", "--fill-currents": "nearest|zero|none", "--fill-distance": "M",
            "--bathymetry-var": "NAME", "--bathymetry-positive": "up|down", "--currents-var": "U,V",
            "--snap-distance": "M",
            "--formats": "LIST", "--start-time": "TIME"}


def _switch(value: str, flag: str) -> bool:
    """on or off, as a bool."""
    from .spec import parse_choice

    return parse_choice(("on", "off"))(value, flag) == "on"


def _spec(name: str, module: str = "spec") -> Callable[[Any, str], Any]:
    """A parser of usecases.spec (or another of its modules), imported when a value needs it (the CLI starts
    fast)."""

    def parse(value: Any, flag: str) -> Any:
        from importlib import import_module

        return getattr(import_module(f"{__package__}.{module}"), name)(value, flag)

    return parse


VEHICLE = (
    Flag("--speed", "vehicle", "speed_mps", float, "Still-water speed Vg, m/s (default 0.3)."),
    Flag("--max-depth", "vehicle", "max_depth_m", float, "Deepest dive the vehicle allows (λ), m (default 1000)."),
    Flag("--bottom-clearance", "vehicle", "bottom_clearance_m", float, "Water kept under each dive, m (default 10)."),
    Flag("--glide-ratio", "vehicle", "glide_ratio", float, "Dive depth over the horizontal length of a cycle "
           "(default 0.2)."),
    Flag("--min-dive-depth", "vehicle", "min_dive_depth_m", float, "Shallowest dive worth gliding, m (default 10)."),
    Flag("--surface-interval", "vehicle", "surface_interval", str, "Surface at most once per this duration (e.g. 4h), "
         "yoing underwater between; default: every cycle (the paper's rule, a Seaglider's).", _spec("parse_duration"),
         shown="DURATION"),
    Flag("--climb-depth", "vehicle", "climb_depth_m", float, "The top of a yo between surfacings, m (default 5).",
         shown="M"),
    Flag("--surface-time", "vehicle", "surface_time", str, "Time at the surface at each surfacing, drifting with "
         "the surface current (default 0; a Slocum takes about 15m).", _spec("parse_surface_time"),
         shown="DURATION"),
    Flag("--glide-frame", "vehicle", "glide_frame", str, "water (default: h/f through the water at a fixed pitch, "
           "as a glider flies) or ground (the paper's rule: h/f over the ground)."),
)
ENVIRONMENT = (
    Flag("--grid", "environment", "grid", Path, "Grid-map NetCDF file (see the README)."),
    Flag("--currents", "environment", "currents", Path, "Currents NetCDF (OSCAR, Copernicus, HYCOM, CF)."),
    Flag("--bathymetry", "environment", "bathymetry", Path, "Bathymetry NetCDF (GEBCO, ETOPO, CF depth)."),
    Flag("--bbox", "environment", "bbox", str, "W,S,E,N in degrees (any longitude convention).", _spec("parse_bbox")),
    Flag("--cell-size", "environment", "cell_size_m", float, "Grid cell size, m (default 1000)."),
    Flag("--time", "environment", "time", str, "ISO 8601 time of the current snapshot (default: the first)."),
    Flag("--time-interp", "environment", "time_interp", str, "nearest (default) or linear."),
    Flag("--current-depth", "environment", "current_depth", str,
           "Current at M metres, or mean:M (average 0..M m); default the surface."),
    Flag("--crs", "environment", "crs", str, "Metric CRS (default: azimuthal equidistant on the box)."),
    Flag("--fill-currents", "environment", "fill_currents", str, "Water where the currents product has no value "
           "(its coastal gap): nearest (default: the nearest value), zero, or none (not entered).",
           _spec("parse_fill")),
    Flag("--fill-distance", "environment", "fill_distance_m", float, "How far from the nearest value the gap is "
           "filled, m (default 50000)."),
    Flag("--bathymetry-var", "environment", "bathymetry_var", str, "The bathymetry variable, when the file's names "
           "and attributes do not say (e.g. ROSE in NOAA's ETOPO5)."),
    Flag("--bathymetry-positive", "environment", "bathymetry_positive", str, "up (heights, negative under the sea) "
           "or down (depths), when the file does not say.", _spec("parse_positive")),
    Flag("--currents-var", "environment", "currents_var", str, "The eastward and northward velocity variables, "
           "when the file's names and attributes do not say.", _spec("parse_var_pair")),
    Flag("--time-varying", "environment", "time_varying", bool, "Plan through every snapshot of the currents from "
           "the mission start on (--time START/END bounds the window)."),
    Flag("--max-memory", "environment", "max_memory", str, "Memory a plan may take at its peak, e.g. 6G (default: "
         "what the machine has free); a larger grid is refused with the estimate.", _spec("parse_memory"),
         shown="SIZE"),
    Flag("--current-ratio", "environment", "current_ratio", str,
           "Rescale currents to max|Vc| = R·Vg; or strong (2.5), middle (1.5), weak (0.5).",
           _spec("parse_current_ratio")),
)
def _list(value: list, flag: str) -> tuple:
    """A repeated option, as a tuple."""
    return tuple(value)


ROUTE = (
    Flag("--start", "route", "start", str, "Start LAT,LON (snapped to the nearest glidable cell).",
           _spec("parse_latlon")),
    Flag("--goal", "route", "goal", str, "Goal LAT,LON (snapped to the nearest glidable cell).",
           _spec("parse_latlon")),
    Flag("--start-cell", "route", "start", str, "Start cell X,Y (0-based column,row).", _spec("parse_cell")),
    Flag("--goal-cell", "route", "goal", str, "Goal cell X,Y (0-based column,row).", _spec("parse_cell")),
    Flag("--snap-distance", "route", "snap_distance_m", float, "How far a start or goal on land or in water too "
           "shallow to glide is moved to the nearest glidable cell, m (default 5000)."),
    Flag("--depart-window", "route", "depart_window", str, "START/END (ISO 8601): plan every departure in it and "
           "keep the earliest arrival (time-varying currents)."),
    Flag("--depart-step", "route", "depart_step", str, "Step between departures of --depart-window, e.g. 6h "
           "(default), 30m, 1d."),
    Flag("--via", "route", "via", list[str], "A point the route must pass, LAT,LON (repeat the option, in order; "
         "without --goal the last is the goal).", _spec("parse_vias", "route_spec"), shown="LAT,LON"),
    Flag("--via-order", "route", "via_order", str, "as-given (default) or best: the fastest order over the via "
         "points (exact up to 8).", _spec("parse_via_order", "route_spec"), shown="as-given|best"),
    Flag("--transect", "route", "transect", tuple[str, str], "A lawn-mower survey: the first line's two ends; "
         "--lines lines, --spacing apart, to the right of it, become via points.",
         _spec("parse_transect", "route_spec"), shown="LAT,LON LAT,LON"),
    Flag("--spacing", "route", "spacing_km", float, "Distance between the survey lines of --transect, km "
         "(negative: to the left).", shown="KM"),
    Flag("--lines", "route", "lines", int, "Survey lines of --transect (default 1).", shown="N"),
    Flag("--avoid", "route", "avoid", list[Path], "A no-go zone file: GeoJSON or KML polygons in longitude/"
         "latitude (repeat the option); no cell any part of which they cover is entered.", _list, shown="FILE"),
)
PLANNER = (
    Flag("--algorithm", "planner", "algorithm", str, "astar (default) | neural | astar-distance | levelset (the "
           "earliest-arrival front, any heading)."),
    Flag("--neighbours", "planner", "neighbours", int, "Moves per cell: 32 (default) or 16 (the piecewise model), or "
           "8 (the paper's model)."),
    Flag("--refine", "planner", "refine", str, "on (default): pull the route taut to any heading in the continuous "
           "field after the search; off: the move graph's route as it is.", _switch),
    Flag("--coarse-to-fine", "planner", "coarse_to_fine", str, "auto (default: on past 4 000 000 cells) | on | off: "
         "plan on a grid 4x coarser, then at full resolution in a corridor round that route."),
    Flag("--neural-gamma", "planner", "neural_gamma", float, "Neural grid γ (weights exp(-γ·t)); default 0.0005."),
    Flag("--neural-beta", "planner", "neural_beta", float, "Neural grid β of g, in (0, 1]; default 1."),
    Flag("--neural-schedule", "planner", "neural_schedule", str, "sweep (default: Gauss-Seidel sweeps) or paper "
           "(the paper's synchronous update); the same optimum."),
)
OUTPUT = (
    Flag("--out", "output", "dir", Path, "Output folder (default: out)."),
    Flag("--formats", "output", "formats", str, f"Comma-separated outputs: {', '.join(DEFAULT)} (the default), and "
           f"on request {', '.join(ON_REQUEST)} (glider mission files; need a grid with a crs).",
           _spec("parse_formats")),
    Flag("--start-time", "output", "start_time", str, "Mission start, ISO 8601 UTC (default: the currents' time)."),
)


SIMULATE = (
    Flag("--replay", "simulate", "replay", Path, "Re-issue the commands recorded in a sim.json.", shown="SIM.JSON"),
    Flag("--mode", "simulate", "mode", str, "closed-loop (default: steer from each fix) or open-loop.",
         shown="closed-loop|open-loop"),
    Flag("--dt", "simulate", "dt", float, "Integration step, s (default 10).", shown="S"),
    Flag("--out", "simulate", "out", Path, "Output folder (default: the plan folder, or DIR/replay).", shown="DIR"),
)
TRUTH = (
    Flag("--truth-currents", "truth", "currents", Path, "Currents the vehicle really meets: a product file (every "
         "snapshot the mission meets) or a grid-map file.", shown="FILE"),
    Flag("--grid", "truth", "grid", Path, "A grid-map file of the plan's cells the vehicle really meets (currents and "
         "seabed)."),
    Flag("--bathymetry", "truth", "bathymetry", Path, "The seabed the vehicle really meets (a product file)."),
    Flag("--time", "truth", "time", str, "Pin one snapshot of --truth-currents (ISO 8601).", shown="TIME"),
    Flag("--time-interp", "truth", "time_interp", str, "nearest (default) or linear, for --time."),
    Flag("--current-depth", "truth", "current_depth", str, "Depth M or mean:M of --truth-currents."),
    Flag("--truth-depths", "truth", "depths_m", str, "Depth levels (m, comma-separated) of a 3-D --truth-currents "
         "product flown through.", _spec("parse_depths"), shown="M,M,…"),
    Flag("--current-noise", "truth", "current_noise_mps", float, "Smooth random error added to the truth, m/s.",
         shown="M/S"),
    Flag("--seed", "truth", "seed", int, "Seed of --current-noise (default 0).", shown="N"),
)
REPLAN = (
    Flag("--replan", "simulate", "replan", bool, "Re-plan at the surface, from the fix to the goal, with the newest "
         "forecast issued by then."),
    Flag("--forecast", "simulate", "forecasts", list[Path], "A forecast for --replan (product or grid-map file; repeat "
         "the option). Its issue time is its forecast_reference_time or time_coverage_start attribute, else its "
         "first time step.", _list, shown="FILE"),
    Flag("--replan-every", "simulate", "replan_every", str, "surfacing (default) or a duration such as 6h.",
         shown="surfacing|DURATION"),
)
SIGNING = (
    Flag("--signing-key", "link", "hex_key", str, "MAVLink 2 signing key, 64 hex digits.", shown="HEX"),
    Flag("--signing-passphrase", "link", "passphrase", str, "Signing key as sha256(passphrase).", shown="TEXT"),
)
GLIDER = (
    Flag("--listen", "glider", "listen", str, "Where to listen: udpin:HOST:PORT (default udpin:127.0.0.1:14550), "
         "tcpin:HOST:PORT or a serial device such as /dev/ttyUSB0,57600.", shown="LINK"),
    Flag("--plan", "glider", "plan", Path, "Fly in this plan folder's grid with its vehicle settings.", shown="DIR"),
    Flag("--speedup", "glider", "speedup", float, "Simulated seconds per wall-clock second (default 1).", shown="X"),
    Flag("--log", "glider", "log", Path, "Record the vehicle's telemetry to this MCAP file.", shown="FILE"),
    Flag("--mode", "glider", "mode", str, "closed-loop (default: steer for each waypoint from the fix) or open-loop "
         "(hold the mission's headings).", shown="closed-loop|open-loop"),
    Flag("--duration", "glider", "duration_s", float, "Stop after this many wall-clock seconds.", shown="S"),
    Flag("--surface-wait", "glider", "surface_wait_s", float, "Wall-clock seconds at the surface after each "
         "surfacing, for a ground station to send a new mission (default 0).", shown="S"),
)
UPLOAD = (
    Flag("--to", "upload", "to", str, "The vehicle's link: udpout:HOST:PORT (default udpout:127.0.0.1:14550: send "
         "to it), udpin:HOST:PORT (wait for it), tcp:HOST:PORT, tcpin:HOST:PORT, or a serial device such as "
         "/dev/ttyUSB0,57600 (a radio).", shown="LINK"),
    Flag("--start", "upload", "start", bool, "Start the mission once it is verified."),
    Flag("--monitor", "upload", "monitor", bool, "Follow the mission to its end (implies --start)."),
    Flag("--record", "upload", "record", Path, "Telemetry MCAP file for --monitor.", shown="FILE"),
    Flag("--timeout", "upload", "timeout_s", float, "Seconds to wait for the vehicle's heartbeat (default 10).",
         shown="S"),
    Flag("--deadline", "upload", "deadline_s", float, "Seconds the upload and its read-back may take in all "
         "(default: 10 + 0.5 per item).", shown="S"),
    Flag("--replan", "upload", "replan", bool, "With --monitor: at each surfacing re-plan from the fix with the "
         "newest forecast in --forecast-dir and upload it."),
    Flag("--forecast-dir", "upload", "forecast_dir", Path, "The folder forecasts arrive in (NetCDF files), for "
         "--replan.", shown="DIR"),
)
ENSEMBLE = (
    Flag("--members", "ensemble", "members", list[Path], "One file per member (repeat the option).", _list,
         shown="FILE"),
    Flag("--perturb", "ensemble", "perturb", int, "Make N members by adding smooth noise to the one environment.",
         shown="N"),
    Flag("--current-noise", "ensemble", "current_noise_mps", float, "The noise of --perturb, m/s (std per "
         "component).", shown="M/S"),
    Flag("--seed", "ensemble", "seed", int, "Seed of --perturb (default 0).", shown="N"),
    Flag("--scheduler", "ensemble", "scheduler", str, "tcp://HOST:PORT of a dask scheduler (default: a local "
         "cluster, one process per core).", shown="ADDRESS"),
    Flag("--workers", "ensemble", "workers", int, "Processes of the local cluster.", shown="N"),
)
EXPORT = (
    Flag("--formats", "export", "formats", str, "Comma-separated (default slocum,seaglider,kml): "
         f"{', '.join(f for f in DEFAULT + ON_REQUEST if f != 'json')}.", _spec("parse_formats")),
    Flag("--out", "export", "out", Path, "Folder for the files (default: the plan folder).", shown="DIR"),
)
GRID = tuple(f for f in ENVIRONMENT if f.key not in ("grid", "current_ratio"))
VEHICLE_ENVIRONMENT = tuple(f for f in ENVIRONMENT if f.key not in ("time_interp", "crs", "current_ratio",
                                                                   "time_varying")) + (
    Flag("--one-snapshot", "environment", "time_varying", bool, "Fly in the one snapshot at --time (default: in "
         "every snapshot of the currents, as they change).", lambda value, flag: not value),)

# The examples each command's --help ends with.
PLAN_EXAMPLES = """\b
Examples:
  glidermission plan                                  the bundled demo, into out/
  glidermission plan my_mission.toml --out plans/a    a mission file (see missions/demo.toml)
  glidermission plan --currents oscar.nc --bathymetry gebco.nc --bbox 121,21,125,26 \\
      --start 21.5,122.8 --goal 24.1,123.3 --neighbours 16 --formats json,waypoints,kml
  glidermission plan --grid out/grid.nc --start-cell 187,55 --goal-cell 238,343 --out again
"""
SIMULATE_EXAMPLES = """\b
Examples:
  glidermission simulate out                          fly out/'s commands closed loop in its own currents
  glidermission simulate out --mode open-loop --current-noise 0.05
  glidermission simulate out --replan --forecast day2.nc --forecast day3.nc
  glidermission simulate --replay out/sim.json
"""
VEHICLE_EXAMPLES = """\b
Examples:
  glidermission vehicle --plan out --speedup 1000     in out/'s grid, on udpin:127.0.0.1:14550
  glidermission vehicle --listen tcpin:127.0.0.1:5760 --signing-passphrase my-key
  glidermission vehicle --listen /dev/ttyUSB0,57600   behind a serial radio
"""
UPLOAD_EXAMPLES = """\b
Examples:
  glidermission upload out                            the plan folder's mission, checked item by item
  glidermission upload out --monitor                  start it and follow it to the end
  glidermission upload out/mission.waypoints --to tcp:127.0.0.1:5760
  glidermission upload out --to /dev/ttyUSB0,57600 --signing-passphrase my-key
"""


def section(given: dict[tuple[str, str], Any], name: str) -> dict[str, Any]:
    """The values given in one section, by key: a request's fields."""
    return {key: value for (sec, key), value in given.items() if sec == name}
