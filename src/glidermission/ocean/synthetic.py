"""Analytic ocean fields: a meandering jet, eddies, a shelf and islands.

They stand in for real data where none can be downloaded: the bundled demo, the paper's ten maps and
the benchmarks are all generated from these, deterministically from a seed.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .gridmap import GridMap

ISLAND_COUNTS = {"none": 0, "few": 3, "many": 14}


@dataclass(frozen=True)
class Eddy:
    """One analytic eddy of the synthetic fields: centre, radius and peak speed."""
    x: float  # fraction of the width
    y: float  # fraction of the height
    radius: float  # fraction of the smaller side
    strength: float  # signed; positive = counter-clockwise


def jet_and_eddies(xf: np.ndarray, yf: np.ndarray, aspect: float, eddies: list[Eddy],
                   meanders: float = 1.5, width: float = 0.12) -> tuple[np.ndarray, np.ndarray]:
    """Unscaled current on fractional coordinates (0..1 across, 0..1 up): a jet plus Gaussian vortices."""
    centre = 0.5 + 0.18 * np.sin(2 * np.pi * meanders * xf)
    slope = 0.18 * 2 * np.pi * meanders * np.cos(2 * np.pi * meanders * xf) / aspect
    core = 1.0 / np.cosh((yf - centre) / width) ** 2
    u = core / np.sqrt(1 + slope**2)
    v = core * slope / np.sqrt(1 + slope**2)
    for e in eddies:
        dx = (xf - e.x) * aspect
        dy = yf - e.y
        g = e.strength * np.exp(-(dx**2 + dy**2) / e.radius**2) / e.radius
        u = u - g * dy
        v = v + g * dx
    return u, v


def islands_mask(xf: np.ndarray, yf: np.ndarray, aspect: float, rng: np.random.Generator, count: int,
                 keep: list[tuple[float, float]]) -> np.ndarray:
    """Land discs of random size, kept away from the given fractional points."""
    land = np.zeros(xf.shape, dtype=bool)
    placed = 0
    while placed < count:
        cx, cy = rng.uniform(0.05, 0.95, 2)
        radius = rng.uniform(0.02, 0.08)
        if any(np.hypot((cx - px) * aspect, cy - py) < radius + 0.06 for px, py in keep):
            continue
        land |= np.hypot((xf - cx) * aspect, yf - cy) < radius
        placed += 1
    return land


def synthetic_grid(rows: int, cols: int, *, seed: int = 0, islands: str = "few", ratio: float = 2.5,
                   speed: float = 0.3, cell_size_m: float = 1000.0,
                   keep: list[tuple[int, int]] | None = None) -> GridMap:
    """A strong-current GridMap with max|Vc| = ratio·speed; `keep` cells (x, y) stay open water."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:rows, 0:cols]
    xf = (xx + 0.5) / cols
    yf = (yy + 0.5) / rows
    aspect = cols / rows
    eddies = [Eddy(*rng.uniform(0.1, 0.9, 2), rng.uniform(0.08, 0.2), rng.choice([-1, 1]) * rng.uniform(0.3, 0.8))
              for _ in range(4)]
    u, v = jet_and_eddies(xf, yf, aspect, eddies, meanders=rng.uniform(0.8, 2.0))
    keep_frac = [((x + 0.5) / cols, (y + 0.5) / rows) for x, y in (keep or [])]
    land = islands_mask(xf, yf, aspect, rng, ISLAND_COUNTS[islands], keep_frac)
    depth = 1500.0 + 2500.0 * (0.5 + 0.5 * np.sin(3 * xf + 2 * yf + rng.uniform(0, 6)))
    depth = np.where(land, -50.0, depth)
    water = ~land
    peak = np.hypot(u, v)[water].max()
    k = ratio * speed / peak
    return GridMap(x=np.arange(cols) * cell_size_m, y=np.arange(rows) * cell_size_m, u=u * k, v=v * k,
                   depth=depth, cell_size_m=cell_size_m)


def georeference(grid: GridMap, lat: float, lon: float) -> GridMap:
    """Place a synthetic grid on the globe: an azimuthal equidistant frame centred on (lat, lon)."""
    from .geo import Projection, aeqd_at

    crs = aeqd_at(lat, lon)
    x = grid.x - (grid.x[0] + grid.x[-1]) / 2
    y = grid.y - (grid.y[0] + grid.y[-1]) / 2
    glat, glon = Projection(crs).latlon(*np.meshgrid(x, y))
    return replace(grid, x=x, y=y, lat=glat, lon=glon, crs=crs)
