"""What an output format declares, and what its writer is given."""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

Job = tuple[str, Callable[[Path], Any]]  # a file's name in the plan folder and what writes it


class PlanOutputs:
    """Built once per plan folder and shared by the formats: the GeoJSON and the MAVLink items."""

    def __init__(self, package: Any):
        self.package = package  # export.plan_json.PlanPackage

    @cached_property
    def geojson(self) -> dict:
        """plan.geojson's document (also inside plan.mcap)."""
        from ...export.geojson import plan_geojson

        return plan_geojson(self.package.mission, self.package.start_time, self.package.zones)

    @cached_property
    def items(self) -> list:
        """The MAVLink mission items (mission.waypoints and mission.plan)."""
        from ...export.mavlink_items import mission_items

        return mission_items(self.package.mission)


@dataclass(frozen=True)
class OutputFormat:
    """One output format: its name, whether it is in the default set, what it needs, the files it may write
    (names, or a pattern of numbered names) and its writer."""

    name: str
    help: str
    default: bool
    needs_mission: bool
    needs_crs: bool
    files: tuple[str, ...]
    jobs: Callable[[PlanOutputs], list[Job]]
    numbered: str | None = None  # a regular expression of the numbered files it writes (Slocum's)

    def writes(self, name: str) -> bool:
        """Whether a file of this name in a plan folder is one this format writes."""
        return name in self.files or (self.numbered is not None and re.fullmatch(self.numbered, name) is not None)
