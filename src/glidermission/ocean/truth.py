"""The truth of a simulation: the sea the vehicle really meets, built from its spec in one call, as `plan` builds
its grid. By default the plan's own grid; or other currents (a product, every snapshot the mission meets, or a
grid-map file of the same cells), another seabed, depth levels to fly through, and a smooth random error."""

from __future__ import annotations

from dataclasses import replace
from datetime import datetime
from pathlib import Path

from ..errors import OptionError
from ..timing import mission_start
from .build import bathymetry_onto, currents_onto
from .currents import expand, snapshot_index
from .flow import FlowField
from .gridfile import is_grid_file, read_grid
from .gridmap import GridMap
from .spec import TruthSpec


def _same_cells(truth: GridMap, forecast: GridMap, name: Path) -> None:
    if truth.shape != forecast.shape or abs(truth.cell_size_m - forecast.cell_size_m) > 1e-6:
        raise OptionError(f"{name}: a {truth.cols}x{truth.rows} grid of {truth.cell_size_m:g} m, but the plan's is "
                          f"{forecast.cols}x{forecast.rows} of {forecast.cell_size_m:g} m; give a grid-map file of "
                          "the plan's cells or a product file")


def _spanning(offsets: list[float], horizon: float) -> list[int]:
    """Snapshots from the last at or before the start to the first at or after the horizon, in time order."""
    order = sorted(range(len(offsets)), key=lambda i: offsets[i])
    first = max((i for i in order if offsets[i] <= 0.0), key=lambda i: offsets[i], default=order[0])
    last = min((i for i in order if offsets[i] >= horizon), key=lambda i: offsets[i], default=order[-1])
    return [i for i in order if offsets[first] <= offsets[i] <= offsets[last]]


def truth_flow(grid: GridMap, truth: TruthSpec, start: datetime, depart_s: float, horizon_s: float) -> FlowField:
    """The sea a vehicle really meets, from its spec, on a plan's cells (`grid`, its forecast): every snapshot of
    the truth's currents product that a mission departing at `start` meets up to `horizon_s` (unless `time` pins
    one), at each of `depths_m` (else the one depth asked for), with the noise asked for."""
    base = grid
    if truth.grid is not None:
        base = read_grid(truth.grid)
        _same_cells(base, grid, truth.grid)
    if truth.bathymetry is not None:
        base = bathymetry_onto(base, truth.bathymetry)
    source = truth.currents
    if source is not None and is_grid_file(source):
        other = read_grid(source)
        _same_cells(other, grid, source)
        base, source = replace(base, u=other.u, v=other.v, time=other.time, series=other.series), None
    if source is None:
        if truth.time is not None or truth.current_depth is not None or truth.depths_m:
            raise OptionError("--time, --current-depth and --truth-depths choose from a currents product; give it "
                              "with --truth-currents FILE")
        flow = FlowField.from_grid(base, depart_s)
    else:
        index = snapshot_index(source) if truth.time is None else []
        times = [t for t, _ in index]
        offsets = [(mission_start(t, None) - start).total_seconds() for t in times]
        chosen = _spanning(offsets, horizon_s) if len(times) > 1 else []
        if len(chosen) > 1:
            snapshots = [index[i] for i in chosen]
        else:  # one snapshot: the one asked for (--time), or the file's own
            files = expand(source)
            snapshots = [(truth.time, files[0] if truth.time is None or len(files) == 1 else
                          min(snapshot_index(source), key=lambda tf: abs(
                              (mission_start(tf[0], None) - mission_start(truth.time, None)).total_seconds()))[1])]
        levels = [f"{d:g}" for d in truth.depths_m] or [truth.current_depth]
        grids = [currents_onto(base, path, when, truth.time_interp, level) for when, path in snapshots
                 for level in levels]
        flow = FlowField.from_grids(grids, times_s=[offsets[i] for i in chosen] if len(chosen) > 1 else [0.0],
                                    depths_m=list(truth.depths_m) or [0.0])
    if truth.current_noise_mps < 0:
        raise OptionError(f"--current-noise must be zero or more m/s; got {truth.current_noise_mps}")
    if truth.current_noise_mps > 0:
        flow = flow.with_noise(truth.current_noise_mps, truth.seed)
    return flow
