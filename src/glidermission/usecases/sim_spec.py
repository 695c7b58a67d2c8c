"""What a simulation is asked (the plan, the mode, the truth, re-planning) and what it gives back."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import OptionError
from ..export.plan_json import PlanPackage
from ..files import check_folder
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
    replay: Path | None = None  # re-issue the commands of this sim.json (the rest of the request is its own)
    out: Path | None = None  # where the run's files go (default: simulation.default_folder)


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


def simulate_request(plan: Path | None, given: dict[tuple[str, str], Any]) -> SimRequest:
    """The request of the command line (usecases.flags: SIMULATE and TRUTH), checked before anything is flown."""
    from .flags import section
    return _request(plan, TruthSpec(**section(given, "truth")), **section(given, "simulate"))


def _request(plan: Path | None, truth: TruthSpec, replay: Path | None = None, mode: str = "closed-loop",
             dt: float = 10.0, out: Path | None = None, replan: bool = False, forecasts: tuple[Path, ...] = (),
             replan_every: str = "surfacing") -> SimRequest:
    if plan is None and replay is None:
        raise OptionError("give a plan folder (PLAN_DIR) or --replay sim.json")
    if out is not None:
        check_folder(out)
    if (forecasts or replan_every != "surfacing") and not replan:
        raise OptionError("--forecast and --replan-every go with --replan")
    again = ReplanSpec(tuple(forecasts), replan_every) if replan else None
    return SimRequest(plan=plan or Path("."), mode=mode, dt=dt, truth=truth, replan=again, replay=replay, out=out)
