"""An ensemble's members, all on one grid: files given one by one, a member dimension of one product or grid
file, or smooth perturbations of one field."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import OptionError
from ..ocean.gridmap import GridMap
from .spec import MissionSpec


@dataclass(frozen=True)
class EnsembleSpec:
    """How an ensemble is made (files, a member dimension or perturbations) and where it runs."""
    members: tuple[Path, ...] = ()  # one file per member (products or grid-map files)
    perturb: int = 0  # or: this many members made by adding smooth noise to the one environment
    current_noise_mps: float = 0.0
    seed: int = 0
    scheduler: str | None = None  # tcp://HOST:PORT of a running cluster; None: a local one
    workers: int | None = None  # processes of the local cluster (default: one per core)


@dataclass(frozen=True)
class Member:
    """One member of an ensemble: its name and its grid."""
    name: str
    grid: GridMap


def perturbed(grid: GridMap, sigma: float, seed: int) -> GridMap:
    """The grid's currents with a smooth random error of σ per component: a member where no ensemble is at hand."""
    from scipy.ndimage import gaussian_filter

    rng = np.random.default_rng(seed)

    def smooth() -> np.ndarray:
        field = gaussian_filter(rng.normal(size=grid.shape), 8.0, mode="wrap")
        return field * (sigma / max(field.std(), 1e-12))

    return replace(grid, u=grid.u + smooth(), v=grid.v + smooth(), series=None)


def members(spec: MissionSpec, ens: EnsembleSpec) -> list[Member]:
    """Every member on one grid: files given one by one, a member dimension, or perturbations of one field."""
    from ..ocean.build import build_grid, load_environment
    from ..ocean.currents import member_count
    from ..ocean.gridfile import grid_members, is_grid_file, read_grid

    env = spec.environment
    speed = spec.vehicle.speed_mps
    out: list[Member] = []
    if ens.members:
        for path in ens.members:
            grid = read_grid(path) if is_grid_file(path) else build_grid(replace(env, currents=Path(path)))
            out.append(Member(Path(path).name, grid))
    elif ens.perturb:
        if not ens.current_noise_mps > 0:
            raise OptionError("--perturb needs --current-noise σ (m/s) > 0")
        base = load_environment(env, speed, spec.vehicle.min_water_m)
        out = [Member(f"perturbed-{i}", perturbed(base, ens.current_noise_mps, ens.seed + i))
               for i in range(ens.perturb)]
    elif env.grid is not None:
        out = [Member(f"member-{i}", read_grid(env.grid, i, env.max_memory)) for i in range(grid_members(env.grid))]
    elif env.currents is not None:
        from ..ocean.build import check_sources

        check_sources(env)
        out = [Member(f"member-{i}", build_grid(env, i)) for i in range(member_count(env.currents))]
    else:
        raise OptionError("no ensemble: give --grid or --currents with a member dimension, --members F..., or "
                          "--perturb N --current-noise σ")
    first = out[0].grid
    for m in out[1:]:
        if m.grid.shape != first.shape or abs(m.grid.cell_size_m - first.cell_size_m) > 1e-6:
            raise OptionError(f"member {m.name}: a {m.grid.cols}x{m.grid.rows} grid, the first is "
                              f"{first.cols}x{first.rows}; every member must be on the same cells")
    if env.current_ratio is not None:
        out = [Member(m.name, m.grid.with_current_ratio(env.current_ratio, speed)) for m in out]
    return [Member(m.name, m.grid.glidable_for(spec.vehicle.min_water_m)) for m in out]
