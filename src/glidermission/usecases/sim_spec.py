"""What a simulation is asked (the plan, the mode, the truth, re-planning) and what it gives back."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..export.plan_json import PlanPackage
from ..ocean.flow import FlowField
from ..ocean.spec import TruthSpec
from ..sim.replanner import Replan
from ..sim.run import SimRun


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
