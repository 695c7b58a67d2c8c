"""The water the simulated vehicle flies in: currents in space, depth and time, and the seabed."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .gridmap import GridMap


@dataclass(frozen=True)
class FlowField:
    """Currents ``u, v[t, z, y, x]`` on the grid's cell centres, at ``times_s`` (from the mission start)
    and ``depths_m`` (positive down); the seabed ``depth[y, x]``. One time or one depth means constant."""

    x0: float
    y0: float
    cell: float
    times_s: np.ndarray
    depths_m: np.ndarray
    u: np.ndarray
    v: np.ndarray
    depth: np.ndarray
    scale: float = 1.0  # m/s per value of u, v (a packed forecast series)

    def __post_init__(self) -> None:
        for name in ("u", "v"):  # float currents as the grid keeps them (float32); packed counts as they are
            values = getattr(self, name)
            if values.dtype.kind == "f":
                object.__setattr__(self, name, np.ascontiguousarray(values, dtype=np.float32))

    @staticmethod
    def from_grid(grid: GridMap, depart_s: float = 0.0) -> FlowField:
        """The grid's currents (all its snapshots, if they change in time) with times from a departure
        `depart_s` after the first snapshot."""
        series = grid.series
        if series is None:
            return FlowField.from_grids([grid], times_s=[0.0], depths_m=[0.0])
        depth = np.where(grid.water, grid.depth, -1.0)
        return FlowField(x0=float(grid.x[0]), y0=float(grid.y[0]), cell=float(grid.cell_size_m),
                         times_s=np.asarray(series.times_s, dtype=float) - depart_s, depths_m=np.zeros(1),
                         u=series.u[:, None], v=series.v[:, None], depth=np.ascontiguousarray(depth, dtype=np.float64),
                         scale=float(series.scale))

    @staticmethod
    def from_grids(grids: list[GridMap], times_s: list[float], depths_m: list[float]) -> FlowField:
        """Grids ordered time-major then depth: grids[i * len(depths) + j] is time i, depth j."""
        nt, nz = len(times_s), len(depths_m)
        first = grids[0]
        if len(grids) == 1:  # the grid's own arrays, not a copy: a basin's currents are 370 MB
            u, v = first.u[None, None], first.v[None, None]
        else:
            u = np.stack([g.u for g in grids]).reshape(nt, nz, *first.shape)
            v = np.stack([g.v for g in grids]).reshape(nt, nz, *first.shape)
        depth = np.where(first.water, first.depth, -1.0)
        return FlowField(x0=float(first.x[0]), y0=float(first.y[0]), cell=float(first.cell_size_m),
                         times_s=np.asarray(times_s, dtype=float), depths_m=np.asarray(depths_m, dtype=float),
                         u=u, v=v, depth=np.ascontiguousarray(depth, dtype=np.float64))

    def with_noise(self, sigma: float, seed: int, correlation_cells: float = 8.0) -> FlowField:
        """Add a smooth random current (std σ per component), the forecast error the commander does not know."""
        from scipy.ndimage import gaussian_filter

        rng = np.random.default_rng(seed)
        shape = self.u.shape[-2:]

        def smooth() -> np.ndarray:
            field = gaussian_filter(rng.normal(size=shape), correlation_cells, mode="wrap")
            return field * (sigma / max(field.std(), 1e-12))

        du, dv = smooth(), smooth()
        u, v = self.currents()
        return FlowField(self.x0, self.y0, self.cell, self.times_s, self.depths_m, u + du, v + dv, self.depth)

    def currents(self) -> tuple[np.ndarray, np.ndarray]:
        """u, v in m/s (float, NaN on land), unpacked."""
        if self.scale == 1.0 and self.u.dtype.kind == "f":
            return self.u, self.v
        land = (self.u == -32768) | (self.v == -32768)
        return np.where(land, np.nan, self.u * self.scale), np.where(land, np.nan, self.v * self.scale)
