"""The vehicle's glide settings (the `[vehicle]` section of a mission), checked for what a vehicle can be."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import OptionError

GLIDE_FRAMES = ("water", "ground")
# (field, option, lowest, highest, unit, why): values outside are typing errors, not vehicles
PLAUSIBLE = (
    ("speed_mps", "--speed", 0.01, 5.0, "m/s", "gliders fly 0.2-0.5 m/s, hybrid AUVs up to about 2"),
    ("glide_ratio", "--glide-ratio", 0.01, 2.0, "", "h/f of a glide is about tan(pitch)/2: 0.1-0.6 at 10-50°"),
    ("max_depth_m", "--max-depth", 1.0, 11_000.0, "m", "the deepest ocean is about 11,000 m"),
    ("bottom_clearance_m", "--bottom-clearance", 0.0, 1_000.0, "m", "metres of water kept under the dive"),
)


@dataclass(frozen=True)
class GlideSettings:
    """The vehicle's glide: speed, λ, clearance over the seabed, h/f, the shallowest useful dive, and whether h/f
    holds through the water (fixed pitch, what a glider does) or over the ground (the paper's rule)."""

    speed_mps: float = 0.3
    max_depth_m: float = 1000.0
    bottom_clearance_m: float = 10.0
    glide_ratio: float = 0.2
    min_dive_depth_m: float = 10.0
    glide_frame: str = "water"
    surface_interval: float | None = None  # s between surfacings, yoing underwater; None: surface every cycle
    climb_depth_m: float = 5.0  # the top of a yo between surfacings
    surface_time: float = 0.0  # s at the surface at each surfacing (the fix and the call), drifting

    @property
    def scheduled(self) -> bool:
        """Whether the glider yos underwater between surfacings (else every V surfaces: the paper's rule)."""
        return self.surface_interval is not None

    @property
    def yo_top_m(self) -> float:
        """The depth a cycle ends at when it does not surface."""
        return self.climb_depth_m if self.scheduled else 0.0

    @property
    def water_frame(self) -> bool:
        return self.glide_frame == "water"

    @property
    def min_water_m(self) -> float:
        """The shallowest water one V fits in: bottom clearance + minimum dive (glidable water)."""
        return self.bottom_clearance_m + self.min_dive_depth_m

    def check(self) -> None:
        for name, flag in (("max_depth_m", "--max-depth"), ("glide_ratio", "--glide-ratio"),
                           ("min_dive_depth_m", "--min-dive-depth")):
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise OptionError(f"{flag} must be a positive number; got {value}")
        if not self.bottom_clearance_m >= 0:
            raise OptionError(f"--bottom-clearance must be zero or more metres; got {self.bottom_clearance_m}")
        if self.min_dive_depth_m > self.max_depth_m:
            raise OptionError("--min-dive-depth is deeper than --max-depth")
        if self.glide_frame not in GLIDE_FRAMES:
            raise OptionError(f"--glide-frame must be water or ground; got '{self.glide_frame}'")
        if not (self.speed_mps > 0 and math.isfinite(self.speed_mps)):
            raise OptionError(f"--speed must be a positive number of m/s; got {self.speed_mps}")
        self._check_schedule()
        for value, flag, low, high, unit, why in PLAUSIBLE:
            given = getattr(self, value)
            if not low <= given <= high:
                raise OptionError(f"{flag} {given:g} is not plausible: give {low:g}..{high:g} {unit} ({why})")

    def _check_schedule(self) -> None:
        if self.surface_interval is not None and not (self.surface_interval > 0
                                                      and math.isfinite(self.surface_interval)):
            raise OptionError(f"--surface-interval must be a positive duration; got {self.surface_interval}")
        if not (self.surface_time >= 0 and math.isfinite(self.surface_time)) or self.surface_time > 86400:
            raise OptionError(f"--surface-time must be 0 to 1 day (a Slocum takes 10-20 min); got "
                              f"{self.surface_time} s")
        if self.scheduled and not 0 <= self.climb_depth_m < self.min_dive_depth_m:
            raise OptionError(f"--climb-depth {self.climb_depth_m:g} m must be zero or more and shallower than "
                              f"--min-dive-depth {self.min_dive_depth_m:g} m (a yo turns between them)")
