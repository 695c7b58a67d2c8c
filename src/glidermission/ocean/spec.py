"""What the ocean stage is asked to read: the `[environment]` section of a mission."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class EnvironmentSpec:
    """A grid-map file, or real currents and bathymetry with the box, cell size, snapshot and depth to read.

    With `time_varying`, every snapshot of the currents in the window `time` = "START/END" (either end may be
    left out) is kept; otherwise `time` picks one snapshot. Water where the currents have no value is filled
    as `fill_currents` says, up to `fill_distance_m` from the nearest value.
    """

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
    time_varying: bool = False
    fill_currents: str = "nearest"  # the coastal gap (ocean/coastal.py): nearest, zero or none
    fill_distance_m: float = 50_000.0
    bathymetry_var: str | None = None  # when the file's names and attributes do not say
    bathymetry_positive: str | None = None  # "up" (heights) or "down" (depths)
    currents_var: tuple[str, str] | None = None  # eastward, northward
    max_memory: int | None = None  # bytes a plan may take at its peak (default: what the machine has free)


@dataclass(frozen=True)
class TruthSpec:
    """What the vehicle really meets, where it is not the plan's own grid."""

    currents: Path | None = None  # a currents product (all its snapshots the mission meets) or a grid-map file
    grid: Path | None = None  # a grid-map file: currents and seabed
    bathymetry: Path | None = None  # a bathymetry product: the seabed
    time: str | None = None  # pin one snapshot of `currents`
    time_interp: str = "nearest"
    current_depth: str | None = None
    depths_m: tuple[float, ...] = ()  # depth levels of a 3-D product to fly through
    current_noise_mps: float = 0.0
    seed: int = 0
