"""The coastal gap: altimetry products (OSCAR, CMEMS L4) carry no current within about one product cell of land,
where gliders are deployed. The gap is filled on the product's own grid before regridding, as ocean-model
pre-processing extends fields over land: each missing sample within `distance_m` (great-circle) of a sample
with a value takes the nearest such value (`nearest`) or 0 (`zero`); `none` leaves it missing, and such water
is then not entered. The bathymetry still decides where the sea is: values filled over land are never used.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import OptionError
from .fields import GeoField

FILLS = ("nearest", "zero", "none")
FILL_DISTANCE_M = 50_000.0
EARTH_RADIUS_M = 6_371_000.0


@dataclass(frozen=True)
class CoastalFill:
    """How the gap is filled: the method and how far from the nearest value."""

    method: str = "nearest"
    distance_m: float = FILL_DISTANCE_M

    def check(self) -> None:
        if self.method not in FILLS:
            raise OptionError(f"--fill-currents must be one of {', '.join(FILLS)}; got '{self.method}'")
        if not (self.distance_m >= 0 and np.isfinite(self.distance_m)):
            raise OptionError(f"--fill-distance must be zero or more metres; got {self.distance_m}")


def _unit_vectors(lat: np.ndarray, lon: np.ndarray) -> np.ndarray:
    la, lo = np.radians(lat), np.radians(lon)
    return np.stack([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)], axis=-1)


def _donors(lat: np.ndarray, lon: np.ndarray, missing: np.ndarray, distance_m: float) -> tuple[np.ndarray, ...]:
    """For each missing sample within reach: its flat index and the flat index of the nearest sample with a value."""
    from scipy.spatial import cKDTree

    lat2, lon2 = np.meshgrid(lat, lon, indexing="ij")
    xyz = _unit_vectors(lat2, lon2).reshape(-1, 3)
    flat = missing.ravel()
    have, want = np.flatnonzero(~flat), np.flatnonzero(flat)
    if have.size == 0 or want.size == 0:
        return np.empty(0, np.int64), np.empty(0, np.int64)
    chord = 2.0 * np.sin(min(distance_m / EARTH_RADIUS_M, np.pi) / 2.0)
    dist, k = cKDTree(xyz[have]).query(xyz[want], distance_upper_bound=chord * (1 + 1e-12))
    reach = np.isfinite(dist)
    return want[reach], have[k[reach]]


def fill_gap(field: GeoField, fill: CoastalFill) -> GeoField:
    """The currents with the gap filled on the product's grid (a sample missing in any component counts as
    missing in all)."""
    fill.check()
    missing = ~np.all([np.isfinite(v) for v in field.values], axis=0)
    if fill.method == "none" or not missing.any():
        return field
    want, donor = _donors(field.lat, field.lon, missing, fill.distance_m)
    out = []
    for values in field.values:
        flat = values.ravel().copy()
        flat[want] = 0.0 if fill.method == "zero" else flat[donor]
        out.append(flat.reshape(values.shape))
    return replace(field, values=tuple(out))


def original_share(field: GeoField, filled: GeoField) -> GeoField:
    """1 where the product had a value, 0 where it was filled, NaN where it is still missing: regridded like the
    currents, a cell's current depends on a filled sample exactly where this comes out below 1."""
    had = np.isfinite(field.values[0]) & np.isfinite(field.values[1])
    has = np.isfinite(filled.values[0]) & np.isfinite(filled.values[1])
    return replace(field, values=(np.where(had, 1.0, np.where(has, 0.0, np.nan)),))
