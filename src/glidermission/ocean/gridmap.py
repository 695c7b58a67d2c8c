"""The GridMap: the one description of the sea that every later stage plans and flies in."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from ..errors import OptionError
from .memory import available_bytes, human, peak_bytes
from .origin import FileOrigin
from .scratch import check_disk
from .series import CurrentSeries

MAX_CELLS = 2**31 - 1  # the planners keep a cell's predecessor as an int32


def check_size(cols: int, rows: int, snapshots: int = 1, what: str = "the grid",
               fix: str = "use a coarser --cell-size or a smaller --bbox", budget: int | None = None) -> None:
    """Refuse, before anything is allocated, a grid whose plan would need more memory than the machine has free
    (or than `budget`, --max-memory), with the estimate; and a series of `snapshots` its scratch disk cannot keep."""
    cells = cols * rows
    need = peak_bytes(cells)
    have = budget if budget is not None else available_bytes()
    if have is not None and need > have:
        whose = "--max-memory allows" if budget is not None else "this machine has free"
        more = "raise --max-memory" if budget is not None else "plan where there is more memory"
        raise OptionError(f"{what} has {cols} x {rows} = {cells:,} cells: planning it needs about {human(need)} at "
                          f"its peak, more than the {human(have)} {whose}; {fix}, or {more}")
    if cells > MAX_CELLS:  # memory enough, but more cells than the planners can number
        raise OptionError(f"{what} has {cols} x {rows} = {cells:,} cells, more than the {MAX_CELLS:,} a plan "
                          f"can index; {fix}")
    if snapshots > 1:
        check_disk(cells, snapshots)


@dataclass(frozen=True)
class GridMap:
    """Currents and water depth on a uniform metric grid.

    Arrays are indexed ``[y, x]``; row 0 is the southernmost row, columns grow eastward.
    ``x``/``y`` are cell-centre coordinates in metres (east/north) of the mission's local frame.
    Depth is positive down; a cell with depth <= 0, or with a NaN current, is land. Glidable water is water at
    least `min_depth_m` deep (bottom clearance + minimum dive, the shallowest water one V fits in): the cells every
    planner may enter. `filled` marks the water whose currents were filled into the product's coastal gap, by the
    method `fill` says; `nogo` the cells of no-go zones (plan/zones.py), obstacles like the shallows. `origin`: the
    grid-map file it was read from, while it holds what was read (ocean/origin.py).
    With `series` (currents that change in time), u and v are its first snapshot and `time` its t0; a cell
    is water only where every snapshot has a current.
    u and v are kept as float32: half the memory of float64 (200 MB at 25 M cells), and finer (under 0.1 µm/s at
    1 m/s) than any product ships its currents; every stage computes with them in float64.
    """

    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    depth: np.ndarray
    cell_size_m: float
    lat: np.ndarray | None = None
    lon: np.ndarray | None = None
    crs: str | None = None
    time: str | None = None
    series: CurrentSeries | None = None
    filled: np.ndarray | None = None
    fill: str | None = None
    min_depth_m: float = 0.0
    nogo: np.ndarray | None = None
    origin: FileOrigin | None = field(default=None, compare=False, repr=False)  # the grid-map file it still is

    def __post_init__(self) -> None:  # a frozen dataclass: its fields are set once, here
        object.__setattr__(self, "u", np.ascontiguousarray(self.u, dtype=np.float32))
        object.__setattr__(self, "v", np.ascontiguousarray(self.v, dtype=np.float32))

    @property
    def shape(self) -> tuple[int, int]:
        return self.u.shape  # type: ignore[return-value]

    @property
    def rows(self) -> int:
        return self.u.shape[0]

    @property
    def cols(self) -> int:
        return self.u.shape[1]

    @cached_property
    def water(self) -> np.ndarray:
        """Cells the vehicle may enter (computed once per grid: every stage asks for it)."""
        finite = np.isfinite(self.u) & np.isfinite(self.v) & np.isfinite(self.depth)
        if self.series is not None:
            finite &= self.series.finite()
        return finite & (np.where(finite, self.depth, 0.0) > 0.0)

    @cached_property
    def deep(self) -> np.ndarray:
        """Water deep enough for one V."""
        if self.min_depth_m <= 0.0:
            return self.water
        return self.water & (np.where(self.water, self.depth, 0.0) >= self.min_depth_m)

    @cached_property
    def glidable(self) -> np.ndarray:
        """Deep water outside the no-go zones: what the planners move through (the rest is an obstacle)."""
        return self.deep if self.nogo is None else self.deep & ~self.nogo

    @property
    def too_shallow_cells(self) -> int:
        """Water cells shallower than `min_depth_m`."""
        return int(self.water.sum() - self.deep.sum())

    @property
    def nogo_cells(self) -> int:
        """Water cells deep enough to glide that no-go zones keep the vehicle out of."""
        return 0 if self.nogo is None else int((self.nogo & self.deep).sum())

    @property
    def filled_cells(self) -> int:
        """Water cells whose currents were filled into the coastal gap."""
        return 0 if self.filled is None else int((self.filled & self.water).sum())

    def cells_at(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """The columns and rows of the cells holding points (metres), the nearest edge cell for a point outside."""
        ix = np.clip(np.rint((np.asarray(x_m) - self.x[0]) / self.cell_size_m), 0, self.cols - 1).astype(np.int64)
        iy = np.clip(np.rint((np.asarray(y_m) - self.y[0]) / self.cell_size_m), 0, self.rows - 1).astype(np.int64)
        return ix, iy

    def cell_at(self, x_m: float, y_m: float) -> tuple[int, int]:
        """The cell (x, y) holding one point (metres)."""
        ix, iy = self.cells_at(x_m, y_m)
        return int(ix), int(iy)

    def touches_nogo(self, x_m: np.ndarray, y_m: np.ndarray) -> bool:
        """Whether any of the points (metres) lies in a no-go zone's cell: a flown track checked along its way."""
        if self.nogo is None:
            return False
        ix, iy = self.cells_at(x_m, y_m)
        return bool(self.nogo[iy, ix].any())

    def known_as(self, origin: FileOrigin) -> GridMap:
        """The same grid, known to be the file `origin` names; its masks are kept (nothing in it changed)."""
        out = replace(self, origin=origin)
        out.__dict__.update({k: v for k, v in self.__dict__.items() if k not in out.__dict__})
        return out

    def keeping_out(self, cells: np.ndarray) -> GridMap:
        """The same sea with `cells` kept out too (a corridor's outside), its water and depth masks not computed
        again (over every snapshot of a series they are the costly ones)."""
        out = replace(self, nogo=cells if self.nogo is None else self.nogo | cells)
        for name in ("water", "deep"):
            if name in self.__dict__:
                out.__dict__[name] = self.__dict__[name]
        return out

    def glidable_for(self, min_depth_m: float) -> GridMap:
        """The same sea for a vehicle that needs `min_depth_m` of water to glide."""
        return self if min_depth_m == self.min_depth_m else replace(self, min_depth_m=float(min_depth_m))

    @cached_property
    def max_current(self) -> float:
        """Largest current speed over water (and over every snapshot), in m/s: worked out once, as a series of
        hundreds of snapshots is read again from its scratch file for it."""
        water = self.water
        if not water.any():
            return 0.0
        if self.series is not None:
            return self.series.max_speed(water)
        return float(np.hypot(self.u[water], self.v[water], dtype=np.float64).max())

    def with_current_ratio(self, ratio: float, speed: float) -> GridMap:
        """Rescale the currents so that max|Vc| = ratio · speed (the paper's current modes)."""
        peak = self.max_current
        if peak == 0.0:
            raise OptionError("--current-ratio cannot rescale a map with no current; leave it out")
        k = ratio * speed / peak  # u·k in float64, then kept as float32: one rounding, not two
        return replace(self, u=self.u.astype(np.float64) * k, v=self.v.astype(np.float64) * k,
                       series=None if self.series is None else self.series.scaled(k))

    def cell_xy(self, cell: tuple[int, int]) -> tuple[float, float]:
        """Metric coordinates of a cell centre."""
        return float(self.x[cell[0]]), float(self.y[cell[1]])

    def cell_latlon(self, cell: tuple[int, int]) -> tuple[float, float] | None:
        if self.lat is None or self.lon is None:
            return None
        return float(self.lat[cell[1], cell[0]]), float(self.lon[cell[1], cell[0]])
