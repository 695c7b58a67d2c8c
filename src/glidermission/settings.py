"""Mission settings: one flat record filled from a mission TOML file, then from command-line options."""

from __future__ import annotations

import json
import math
import re
import tomllib
from dataclasses import dataclass, field, fields, replace
from importlib import resources
from pathlib import Path
from typing import Any

from .errors import InputFileError, OptionError

CURRENT_MODES = {"strong": 2.5, "middle": 1.5, "weak": 0.5}
FORMATS = ("json", "geojson", "waypoints", "plan", "mcap", "rrd")


@dataclass(frozen=True)
class Endpoint:
    """A start or goal: a grid cell (x, y), or a geographic position snapped to the nearest water cell."""

    cell: tuple[int, int] | None = None
    latlon: tuple[float, float] | None = None

    def describe(self) -> str:
        if self.cell is not None:
            return f"cell {self.cell[0]},{self.cell[1]}"
        assert self.latlon is not None
        return f"{self.latlon[0]:.5f},{self.latlon[1]:.5f}"


@dataclass(frozen=True)
class Settings:
    """Everything a plan needs; field names are the mission-file keys."""

    speed_mps: float = 0.3
    max_depth_m: float = 1000.0
    glide_ratio: float = 0.2
    bottom_clearance_m: float = 10.0
    min_dive_depth_m: float = 10.0
    grid: Path | None = None
    currents: Path | None = None
    bathymetry: Path | None = None
    bbox: tuple[float, float, float, float] | None = None
    cell_size_m: float = 1000.0
    time: str | None = None
    time_interp: str = "nearest"
    current_depth: str | None = None
    current_ratio: float | None = None
    crs: str | None = None
    start: Endpoint | None = None
    goal: Endpoint | None = None
    algorithm: str = "astar"
    neural_gamma: float = 0.0005
    neural_beta: float = 1.0
    neural_v: float = 200.0
    neural_r: float = 2.0
    out: Path = Path("out")
    formats: tuple[str, ...] = FORMATS
    start_time: str | None = None
    source: Path | None = field(default=None, compare=False)

    def override(self, **options: Any) -> Settings:
        """Command-line options win over the file; None means 'not given'."""
        return replace(self, **{k: v for k, v in options.items() if v is not None})


SECTIONS = {
    "vehicle": {"speed_mps": "speed_mps", "max_depth_m": "max_depth_m", "glide_ratio": "glide_ratio",
                "bottom_clearance_m": "bottom_clearance_m", "min_dive_depth_m": "min_dive_depth_m"},
    "environment": {"grid": "grid", "currents": "currents", "bathymetry": "bathymetry", "bbox": "bbox",
                    "cell_size_m": "cell_size_m", "time": "time", "time_interp": "time_interp",
                    "current_depth": "current_depth", "current_ratio": "current_ratio", "crs": "crs"},
    "route": {"start": "start", "goal": "goal"},
    "planner": {"algorithm": "algorithm", "neural_gamma": "neural_gamma", "neural_beta": "neural_beta",
                "neural_v": "neural_v", "neural_r": "neural_r"},
    "output": {"dir": "out", "formats": "formats", "start_time": "start_time"},
}


def schema_text(name: str) -> str:
    """A JSON Schema shipped with the package (schemas/ in the repository)."""
    return resources.files("glidermission").joinpath("schemas", name).read_text(encoding="utf-8")


def _schema() -> dict:
    return json.loads(schema_text("mission.schema.json"))


def _line_of(text: str, section: str | None, key: str | None) -> int | None:
    """Line number of `key` inside `[section]` (or of the section header) in the TOML text."""
    current = None
    for number, line in enumerate(text.splitlines(), start=1):
        header = re.match(r"\s*\[([^\]]+)\]", line)
        if header:
            current = header.group(1).strip()
            if key is None and current == section:
                return number
            continue
        if key is not None and current == section and re.match(rf"\s*{re.escape(key)}\s*=", line):
            return number
    return None


def _validate(path: Path, text: str, data: dict) -> None:
    from jsonschema import Draft202012Validator

    errors = sorted(Draft202012Validator(_schema()).iter_errors(data), key=lambda e: list(e.path))
    if not errors:
        return
    err = errors[0]
    parts = [str(p) for p in err.path]
    if err.validator == "additionalProperties":
        unknown = sorted(set(err.instance) - set(err.schema.get("properties", {})))
        parts.append(unknown[0])
        message = f"unknown key '{unknown[0]}'"
    else:
        message = err.message
    section = parts[0] if parts else None
    key = parts[1] if len(parts) > 1 else None
    line = _line_of(text, section, key) if section else None
    if key is None and section is not None and section not in SECTIONS:
        line = _line_of(text, section, None)
    where = f"{path}" + (f":{line}" if line else "")
    name = ".".join(parts) if parts else "(top level)"
    raise InputFileError(f"{where}: {name}: {message}; see schemas/mission.schema.json for the keys and types")


def parse_endpoint(value: Any, what: str) -> Endpoint:
    if isinstance(value, dict):
        if "cell" in value:
            return Endpoint(cell=(int(value["cell"][0]), int(value["cell"][1])))
        return Endpoint(latlon=(float(value["lat"]), float(value["lon"])))
    raise OptionError(f"{what}: give {{lat = …, lon = …}} or {{cell = [x, y]}}")


def parse_cell(text: str, what: str) -> tuple[int, int]:
    match = re.fullmatch(r"\s*(-?\d+)\s*,\s*(-?\d+)\s*", text or "")
    if not match:
        raise OptionError(f"{what} '{text}' is not a cell; write it as X,Y (0-based column,row), e.g. 3,7")
    return int(match.group(1)), int(match.group(2))


def parse_latlon(text: str, what: str) -> tuple[float, float]:
    parts = (text or "").split(",")
    try:
        lat, lon = (float(p) for p in parts)
    except ValueError:
        raise OptionError(f"{what} '{text}' is not a position; write it as LAT,LON in degrees, e.g. 23.5,122.1") \
            from None
    if not (-90.0 <= lat <= 90.0) or not math.isfinite(lon):
        raise OptionError(f"{what} '{text}': latitude must be within -90..90 degrees")
    return lat, lon


def parse_bbox(value: str | list, what: str = "--bbox") -> tuple[float, float, float, float]:
    parts = value.split(",") if isinstance(value, str) else value
    try:
        w, s, e, n = (float(p) for p in parts)
    except (TypeError, ValueError):
        raise OptionError(f"{what} '{value}' is not a box; write it as W,S,E,N in degrees, e.g. 121,21,125,26") \
            from None
    if not (-90.0 <= s < n <= 90.0):
        raise OptionError(f"{what} '{value}': south must be below north, both within -90..90 degrees")
    if not (math.isfinite(w) and math.isfinite(e)) or w == e:
        raise OptionError(f"{what} '{value}': west and east must differ")
    return w, s, e, n


def parse_current_ratio(value: str | float) -> float:
    if isinstance(value, str) and value.strip().lower() in CURRENT_MODES:
        return CURRENT_MODES[value.strip().lower()]
    try:
        ratio = float(value)
    except (TypeError, ValueError):
        raise OptionError(
            f"--current-ratio '{value}' is neither a number nor one of strong, middle, weak"
        ) from None
    if not (ratio >= 0.0 and math.isfinite(ratio)):
        raise OptionError(f"--current-ratio must be zero or more; got {value}")
    return ratio


def parse_formats(value: str | list) -> tuple[str, ...]:
    items = [f.strip().lower() for f in (value.split(",") if isinstance(value, str) else value) if f.strip()]
    bad = [f for f in items if f not in FORMATS]
    if bad or not items:
        raise OptionError(f"--formats: unknown format '{bad[0] if bad else value}'; choose from {', '.join(FORMATS)}")
    return tuple(dict.fromkeys(items))


def load_mission(path: Path) -> Settings:
    """Read and validate a mission TOML file.

    Input files are found relative to the mission file's folder; the output folder is relative to
    where the command runs, so a bundled mission never writes into the installation.
    """
    path = Path(path)
    if not path.is_file():
        raise InputFileError(f"{path}: no such mission file")
    text = path.read_text(encoding="utf-8", errors="replace")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputFileError(f"{path}: not valid TOML ({exc}); fix the syntax") from None
    _validate(path, text, data)
    values: dict[str, Any] = {}
    for section, keys in SECTIONS.items():
        for key, name in keys.items():
            if key in data.get(section, {}):
                values[name] = data[section][key]
    base = path.parent
    for name in ("grid", "currents", "bathymetry"):
        if name in values:
            values[name] = (base / values[name]).resolve()
    if "out" in values:
        values["out"] = Path(values["out"])
    if "bbox" in values:
        values["bbox"] = parse_bbox(values["bbox"], f"{path}: environment.bbox")
    for name in ("start", "goal"):
        if name in values:
            values[name] = parse_endpoint(values[name], f"{path}: route.{name}")
    if "current_ratio" in values:
        values["current_ratio"] = parse_current_ratio(values["current_ratio"])
    if "current_depth" in values:
        values["current_depth"] = str(values["current_depth"])
    if "formats" in values:
        values["formats"] = parse_formats(values["formats"])
    known = {f.name for f in fields(Settings)}
    assert set(values) <= known
    return Settings(source=path, **values)
