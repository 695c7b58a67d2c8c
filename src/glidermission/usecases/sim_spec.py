"""What a simulation is asked (the plan, the mode, the truth, re-planning) and what it gives back."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..export.plan_json import PlanPackage
from ..ocean.flow import FlowField
from ..sim.replanner import Replan
from ..sim.run import SimRun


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


@dataclass(frozen=True)
class ReplanSpec:
    """Re-plan at the surface with the newest of these forecasts issued by then."""

    forecasts: tuple[Path, ...] = ()
    every: str = "surfacing"  # or a duration: 6h, 30m, 1d


@dataclass(frozen=True)
class SimRequest:
    """What a simulation is asked: the plan, the mode, the step, the truth and re-planning."""
    plan: Path
    mode: str = "closed-loop"
    dt: float = 10.0
    truth: TruthSpec = field(default_factory=TruthSpec)
    replan: ReplanSpec | None = None


@dataclass(frozen=True)
class Simulation:
    """A simulated run with all it was made of: the plan, the request, the run, the truth it was flown in, the
    plan.json it was flown on (its sha256) and the re-plans made at the surface."""

    package: PlanPackage
    request: SimRequest
    run: SimRun
    truth: FlowField
    fingerprint: str | None
    replans: tuple[Replan, ...] = ()
    replay_of: Path | None = None
