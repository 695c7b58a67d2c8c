"""Small colour ramps for images and meshes, so the recorders need no plotting library."""

from __future__ import annotations

import numpy as np

# A perceptually ordered dark-blue → teal → yellow ramp (five stops, linearly interpolated).
STOPS = np.array([[0.07, 0.04, 0.33], [0.17, 0.35, 0.56], [0.13, 0.57, 0.55], [0.37, 0.79, 0.38],
                  [0.99, 0.91, 0.14]])


def ramp(values: np.ndarray, low: float, high: float, land: tuple[int, int, int] = (40, 40, 40)) -> np.ndarray:
    """uint8 RGB of values scaled from low to high; NaN gets the land colour."""
    t = np.clip((values - low) / max(high - low, 1e-12), 0.0, 1.0)
    pos = np.nan_to_num(t) * (len(STOPS) - 1)
    i = np.minimum(pos.astype(int), len(STOPS) - 2)
    frac = (pos - i)[..., None]
    rgb = (STOPS[i] * (1 - frac) + STOPS[i + 1] * frac) * 255.0
    rgb[~np.isfinite(values)] = land
    return rgb.astype(np.uint8)
