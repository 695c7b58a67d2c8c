"""The output formats of a plan folder, one module each, as xarray keeps its backends: each declares its name,
whether it is written by default, what it needs (a mission, a georeferenced grid), the files it may write and its
writer. The format lists, the help text and what a new plan replaces all derive from this registry."""

from __future__ import annotations

from . import geojson, glider, json_grid, kml, mcap, mission_plan, rrd, waypoints
from .format import OutputFormat, PlanOutputs

REGISTRY: dict[str, OutputFormat] = {f.name: f for f in (json_grid.FORMAT, geojson.FORMAT, waypoints.FORMAT,
                                                         mission_plan.FORMAT, mcap.FORMAT, rrd.FORMAT,
                                                         glider.SLOCUM, glider.SEAGLIDER, kml.FORMAT)}
DEFAULT = tuple(name for name, f in REGISTRY.items() if f.default)
ALL = tuple(REGISTRY)
ON_REQUEST = tuple(name for name, f in REGISTRY.items() if not f.default)
GEOREFERENCED = tuple(name for name, f in REGISTRY.items() if f.needs_crs)

__all__ = ["ALL", "DEFAULT", "GEOREFERENCED", "ON_REQUEST", "REGISTRY", "OutputFormat", "PlanOutputs"]
