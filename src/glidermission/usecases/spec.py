"""A mission as its stages ask for it: vehicle, environment, route, planner and output, from a TOML mission file
and the command line (which wins), by one precedence rule for every command."""

from __future__ import annotations

import json
import math
import re
import tomllib
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from ..errors import InputFileError, OptionError
from ..files import MB, read_text
from ..ocean.spec import EnvironmentSpec
from ..plan.spec import DEFAULT_PLANNER, PlannerSpec
from ..resources import schema_text
from ..travel.mission import GlideSettings
from .outputs import ALL, DEFAULT
from .route_spec import ROUTE_PARSERS, Endpoint, RouteSpec, parse_cell, parse_latlon

__all__ = ["Endpoint", "RouteSpec", "parse_cell", "parse_latlon"]  # the route's own, where every parser is found

CURRENT_MODES = {"strong": 2.5, "middle": 1.5, "weak": 0.5}
FORMATS = DEFAULT  # the default set (usecases/outputs: one module a format)
ALL_FORMATS = ALL


@dataclass(frozen=True)
class OutputSpec:
    """The `[output]` section: folder, formats and the mission start."""
    dir: Path = Path("out")
    formats: tuple[str, ...] = FORMATS
    start_time: str | None = None


@dataclass(frozen=True)
class MissionSpec:
    """Field names of each section are the mission file's keys (schemas/mission.schema.json)."""

    vehicle: GlideSettings = field(default_factory=GlideSettings)
    environment: EnvironmentSpec = field(default_factory=EnvironmentSpec)
    route: RouteSpec = field(default_factory=RouteSpec)
    planner: PlannerSpec = DEFAULT_PLANNER
    output: OutputSpec = field(default_factory=OutputSpec)
    source: Path | None = None  # the mission file it was read from


SECTIONS = tuple(f.name for f in fields(MissionSpec) if f.name != "source")
SOURCES = ("grid", "currents", "bathymetry")  # an environment on the command line replaces the file's


def resolve(base: MissionSpec, given: dict[tuple[str, str], Any]) -> MissionSpec:
    """The one precedence rule: values given (section, key) → value win over `base`; None means not given.
    Sections that are not the mission's (a command's own options, usecases.flags) are left to their command."""
    given = {k: v for k, v in given.items() if v is not None and k[0] in SECTIONS}
    env = base.environment
    if any(("environment", key) in given for key in ("grid", "currents")):
        env = replace(env, grid=None, currents=None, bathymetry=None)
    sections = {name: getattr(base, name) for name in SECTIONS}
    sections["environment"] = env
    for (section, key), value in given.items():
        sections[section] = replace(sections[section], **{key: value})
    return replace(base, **sections)


# ---- parsing values, from the command line (text) or the mission file (TOML values) --------------------------

def parse_bbox(value: str | list, what: str = "--bbox") -> tuple[float, float, float, float]:
    """W,S,E,N as a box, with a hint when the corners look swapped or the box crosses the antimeridian."""
    parts = value.split(",") if isinstance(value, str) else value
    try:
        w, s, e, n = (float(p) for p in parts)
    except (TypeError, ValueError):
        raise OptionError(f"{what} '{value}' is not a box; write it as W,S,E,N in degrees, e.g. 121,21,125,26") \
            from None
    if not (-90.0 <= s < n <= 90.0):
        swapped = f"; did you mean {w:g},{n:g},{e:g},{s:g}?" if -90.0 <= n < s <= 90.0 else ""
        raise OptionError(f"{what} '{value}': south must be below north, both within -90..90 degrees (the order "
                          f"is W,S,E,N){swapped}")
    if not (math.isfinite(w) and math.isfinite(e)) or w == e:
        raise OptionError(f"{what} '{value}': west and east must differ")
    span = (e - w) % 360.0
    if span > 180.0:
        raise OptionError(f"{what} '{value}' spans {span:g}° of longitude eastward from {w:g} to {e:g} (west above "
                          f"east crosses the antimeridian); did you mean {e:g},{s:g},{w:g},{n:g}? A box is at most "
                          "180° wide")
    return w, s, e, n


def parse_current_ratio(value: str | float, what: str = "--current-ratio") -> float:
    """A number, or one of the paper's modes strong, middle, weak."""
    if isinstance(value, str) and value.strip().lower() in CURRENT_MODES:
        return CURRENT_MODES[value.strip().lower()]
    try:
        ratio = float(value)
    except (TypeError, ValueError):
        raise OptionError(f"{what} '{value}' is neither a number nor one of strong, middle, weak") from None
    if not (ratio >= 0.0 and math.isfinite(ratio)):
        raise OptionError(f"{what} must be zero or more; got {value}")
    return ratio


def parse_formats(value: str | list, what: str = "--formats") -> tuple[str, ...]:
    """A comma-separated list of output formats, each one known."""
    items = [f.strip().lower() for f in (value.split(",") if isinstance(value, str) else value) if f.strip()]
    bad = [f for f in items if f not in ALL_FORMATS]
    if bad or not items:
        raise OptionError(f"{what}: unknown format '{bad[0] if bad else value}'; choose from {', '.join(ALL_FORMATS)}")
    return tuple(dict.fromkeys(items))


def parse_memory(text: str | int, what: str = "--max-memory") -> int:
    """Bytes from 6G, 500M, 2.5GiB."""
    from ..ocean.memory import parse_memory as parse

    return parse(str(text), what)


def parse_depths(text: str, what: str = "--truth-depths") -> tuple[float, ...]:
    """Depth levels in metres, shallowest first: 0,100,500."""
    try:
        depths = tuple(float(d) for d in text.split(","))
    except ValueError:
        raise OptionError(f"{what} '{text}' must be metres separated by commas, e.g. 0,100,500") from None
    if any(not d >= 0 for d in depths) or list(depths) != sorted(depths):
        raise OptionError(f"{what} must be zero or more metres, shallowest first")
    return depths


def parse_duration(text: str | float, what: str = "--depart-step") -> float:
    """Seconds from 90, 90s, 30m, 6h or 1d."""
    match = re.fullmatch(r"\s*([0-9]*\.?[0-9]+)\s*([smhd]?)\s*", str(text))
    if not match or float(match.group(1)) <= 0:
        raise OptionError(f"{what} '{text}' is not a positive duration; write e.g. 30m, 6h or 1d")
    return float(match.group(1)) * {"": 1, "s": 1, "m": 60, "h": 3600, "d": 86400}[match.group(2)]


def parse_surface_time(text: str | float, what: str = "--surface-time") -> float:
    """Seconds at the surface: 0, or a duration as parse_duration reads it."""
    return 0.0 if str(text).strip() in ("0", "0.0", "0s") else parse_duration(text, what)


def parse_var_pair(value: str | list, what: str = "--currents-var") -> tuple[str, str]:
    """U,V: the eastward and northward velocity variables."""
    parts = [p.strip() for p in (value.split(",") if isinstance(value, str) else value)]
    if len(parts) != 2 or not all(parts):
        raise OptionError(f"{what} '{value}' must name two variables, eastward then northward, e.g. uo,vo")
    return parts[0], parts[1]


def parse_choice(choices: tuple[str, ...]):
    """A parser that takes one of a few words, whatever their case."""
    def parse(value: str, what: str) -> str:
        text = str(value).strip().lower()
        if text not in choices:
            raise OptionError(f"{what} must be one of {', '.join(choices)}; got '{value}'")
        return text
    return parse


parse_fill = parse_choice(("nearest", "zero", "none"))
parse_positive = parse_choice(("up", "down"))


# How a mission file's value becomes a spec value; keys not listed are taken as they are.
FILE_PARSERS = {
    ("environment", "bbox"): parse_bbox,
    ("environment", "current_ratio"): parse_current_ratio,
    ("environment", "current_depth"): lambda value, what: str(value),
    ("environment", "currents_var"): parse_var_pair,
    ("environment", "max_memory"): parse_memory,
    **ROUTE_PARSERS,
    ("vehicle", "surface_interval"): parse_duration,
    ("vehicle", "surface_time"): parse_surface_time,
    ("output", "formats"): parse_formats,
    ("output", "dir"): lambda value, what: Path(value),
}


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

    schema = json.loads(schema_text("mission.schema.json"))
    errors = sorted(Draft202012Validator(schema).iter_errors(data), key=lambda e: list(e.path))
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


def mission_spec(mission: Path | None, given: dict[tuple[str, str], Any], own_environment: bool = False
                 ) -> MissionSpec:
    """The one rule for every command's mission: the mission file given, else the bundled demo unless the command
    line (or the command itself, `own_environment`) brings an environment; then the options over it."""
    from ..resources import demo_mission

    brought = own_environment or any(given.get(("environment", key)) is not None for key in SOURCES)
    if mission is None:
        mission = None if brought else demo_mission()
    return resolve(MissionSpec() if mission is None else load_mission(mission), given)


def load_mission(path: Path) -> MissionSpec:
    """Read and validate a mission TOML file.

    Input files are found relative to the mission file's folder; the output folder is relative to
    where the command runs, so a bundled mission never writes into the installation.
    """
    path = Path(path)
    if not path.exists():
        raise InputFileError(f"{path}: no such mission file")
    try:
        text = read_text(path, MB, "mission file")
        data = tomllib.loads(text)
    except UnicodeDecodeError:
        raise InputFileError(f"{path}: not UTF-8 text; a mission file is TOML") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputFileError(f"{path}: not valid TOML ({exc}); fix the syntax") from None
    _validate(path, text, data)
    values: dict[tuple[str, str], Any] = {}
    for section in SECTIONS:
        for key, value in data.get(section, {}).items():
            parse = FILE_PARSERS.get((section, key))
            if section == "environment" and key in SOURCES:
                value = (path.parent / value).resolve()
            elif (section, key) == ("route", "avoid"):
                value = [(path.parent / v).resolve() for v in value]
            values[(section, key)] = parse(value, f"{path}: {section}.{key}") if parse else value
    return resolve(MissionSpec(source=path), values)
