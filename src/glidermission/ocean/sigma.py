"""Terrain-following levels (CF's ocean_sigma and ocean_s coordinates, as ROMS writes them): the depth of each
level in each column, and the weights that take a column's current at a depth or averaged down to it. On such
levels a depth is a different level in every column, so --current-depth cannot pick levels for the whole file."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputFileError

TERRAIN_FOLLOWING = ("ocean_s_coordinate", "ocean_sigma")
_NEEDS = {"ocean_sigma_coordinate": ("sigma", "depth"),
          "ocean_s_coordinate": ("s", "depth", "a", "b", "depth_c"),
          "ocean_s_coordinate_g1": ("s", "C", "depth", "depth_c"),
          "ocean_s_coordinate_g2": ("s", "C", "depth", "depth_c")}


def terrain_following(coord) -> bool:
    """Whether a vertical coordinate is terrain-following (its values are fractions of the water column)."""
    return str(coord.attrs.get("standard_name", "")).startswith(TERRAIN_FOLLOWING)


@dataclass(frozen=True)
class Formula:
    """CF's formula for the levels' heights: its kind, the terms per level (s or sigma, C), the constants
    (depth_c, a, b), and the names of the sea-floor depth and of the free surface (None: at rest)."""

    kind: str
    per_level: dict[str, np.ndarray]
    constants: dict[str, float]
    depth: str
    eta: str | None


def formula_of(ds, coord, path: Path) -> Formula:
    """The formula a coordinate's standard_name and formula_terms give; refused in one line when they do not."""
    kind = str(coord.attrs.get("standard_name", ""))
    terms = dict(re.findall(r"(\w+)\s*:\s*(\S+)", str(coord.attrs.get("formula_terms", ""))))
    needs = _NEEDS.get(kind)
    missing = [t for t in needs or () if t not in terms or terms[t] not in ds.variables]
    if needs is None or missing:
        what = f"no formula for '{kind}'" if needs is None else f"no {', '.join(missing)} in its formula_terms"
        raise InputFileError(f"{path}: its levels '{coord.name}' follow the terrain and there is {what}, so their "
                             "depths are unknown; leave out --current-depth (the surface is read), or give a file on "
                             "depth levels")
    per_level = {t: np.asarray(ds[terms[t]].values, dtype=float) for t in ("s", "sigma", "C") if t in needs}
    constants = {t: float(ds[terms[t]].values) for t in ("depth_c", "a", "b") if t in needs}
    eta = terms.get("eta")
    return Formula(kind, per_level, constants, terms["depth"], eta if eta in ds.variables else None)


def level_depths(formula: Formula, seabed: np.ndarray, eta: np.ndarray) -> np.ndarray:
    """Depth (m, positive down) of every level in every column: (levels, rows, cols), from the sea-floor depth
    and the free surface (rows, cols)."""
    h, zeta = seabed[None], eta[None]
    if formula.kind == "ocean_sigma_coordinate":
        return -(zeta + formula.per_level["sigma"][:, None, None] * (h + zeta))
    s = formula.per_level["s"][:, None, None]
    hc = formula.constants["depth_c"]
    if formula.kind == "ocean_s_coordinate":
        a, b = formula.constants["a"], formula.constants["b"]
        c = (1 - b) * np.sinh(a * s) / np.sinh(a) + b * (np.tanh(a * (s + 0.5)) / (2 * np.tanh(0.5 * a)) - 0.5)
        return -(zeta * (1 + s) + hc * s + (h - hc) * c)
    c = formula.per_level["C"][:, None, None]
    if formula.kind == "ocean_s_coordinate_g1":
        stretched = hc * s + (h - hc) * c
        return -(stretched + zeta * (1 + stretched / h))
    stretched = (hc * s + h * c) / (hc + h)
    return -(zeta + (zeta + h) * stretched)


def column_weights(depths: np.ndarray, seabed: np.ndarray, target: float, mean: bool) -> np.ndarray:
    """Weights (levels, rows, cols) that give each column's current at `target` m (linear between the levels
    around it), or with `mean` averaged from the surface down to it; the profile is held at the top level above
    it and at the bottom level down to the seabed, and no water is below the seabed (a point there gets no weight,
    an average stops at the seabed)."""
    order = np.argsort(depths, axis=0)
    d = np.take_along_axis(depths, order, axis=0)
    w = np.zeros_like(d)
    n = d.shape[0]
    if not mean:
        below = np.minimum((d < target).sum(axis=0), n - 1)[None]  # the first level at or under the target
        d0 = np.take_along_axis(d, np.maximum(below - 1, 0), axis=0)
        d1 = np.take_along_axis(d, below, axis=0)
        inside = (below > 0) & (target <= d1)
        f = np.where(inside, (target - d0) / np.where(inside, d1 - d0, 1.0), 1.0)
        np.put_along_axis(w, np.maximum(below - 1, 0), np.where(inside, 1.0 - f, 0.0), axis=0)
        np.put_along_axis(w, below, np.take_along_axis(w, below, axis=0) + f, axis=0)
        w *= target <= seabed[None]
    else:
        end = np.minimum(target, seabed)  # the average stops at the seabed where the sea is shallower
        w[0] = np.clip(end, 0.0, d[0])  # held at the top level up to the surface
        for k in range(n - 1):
            a, b = d[k], d[k + 1]
            part = np.clip(end - a, 0.0, b - a)  # the stretch of [a, b] above the end
            f = np.where(b > a, part / np.where(b > a, b - a, 1.0), 0.0)
            w[k] += part * (1.0 - 0.5 * f)
            w[k + 1] += part * 0.5 * f
        w[n - 1] += np.maximum(end - d[n - 1], 0.0)  # held at the bottom level down to the seabed
        with np.errstate(invalid="ignore", divide="ignore"):
            w = np.where(end > 0, w / end, 0.0)
        w[0] = np.where(end > 0, w[0], 1.0)  # a zero-metre average is the top level
    out = np.empty_like(w)
    np.put_along_axis(out, order, w, axis=0)
    return out
