"""`simulate` as a library call: read the plan, build forecast and truth, fly, and write the results."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import OptionError
from .commander import ClosedLoop, OpenLoop, Replay
from .environment import flows
from .planned import PlannedMission, read_planned
from .report import read_replay, sim_document
from .run import SimRun, fly

MODES = ("closed-loop", "open-loop")


@dataclass(frozen=True)
class SimRequest:
    plan: Path
    mode: str = "closed-loop"
    dt: float = 10.0
    environment: dict[str, Any] | None = None  # plan-style environment options for the truth
    truth_currents: Path | None = None
    current_noise: float = 0.0
    seed: int = 0
    truth_depths: tuple[float, ...] = ()

    def record(self) -> dict[str, Any]:
        env = {k: (str(v) if isinstance(v, Path) else v) for k, v in (self.environment or {}).items()
               if v is not None}
        return {"plan": str(Path(self.plan).resolve()), "mode": self.mode, "dt_s": self.dt, "environment": env,
                "truth_currents": None if self.truth_currents is None else str(Path(self.truth_currents).resolve()),
                "current_noise_mps": self.current_noise, "seed": self.seed,
                "truth_depths_m": list(self.truth_depths)}

    @staticmethod
    def from_record(record: dict[str, Any]) -> SimRequest:
        env = dict(record.get("environment") or {})
        for key in ("grid", "currents", "bathymetry"):
            if env.get(key) is not None:
                env[key] = Path(env[key])
        if env.get("bbox") is not None:
            env["bbox"] = tuple(env["bbox"])
        truth = record.get("truth_currents")
        return SimRequest(plan=Path(record["plan"]), mode=record["mode"], dt=float(record["dt_s"]), environment=env,
                          truth_currents=None if truth is None else Path(truth),
                          current_noise=float(record["current_noise_mps"]), seed=int(record["seed"]),
                          truth_depths=tuple(float(d) for d in record.get("truth_depths_m", [])))


def run_simulation(request: SimRequest, replay: Path | None = None,
                   progress: Callable[[float], None] | None = None
                   ) -> tuple[PlannedMission, SimRun, dict[str, Any]]:
    """Fly a plan (or replay a recorded run's commands) and return the plan, the run and its sim.json."""
    commands = None
    if replay is not None:
        record, commands = read_replay(replay)
        request = SimRequest.from_record(record)
    if request.mode not in MODES:
        raise OptionError(f"--mode must be one of {', '.join(MODES)}; got '{request.mode}'")
    if not request.dt > 0:
        raise OptionError(f"--dt must be a positive number of seconds; got {request.dt}")
    plan = read_planned(request.plan)
    forecast, truth = flows(plan, request.environment or {}, request.truth_currents, request.current_noise,
                            request.seed, list(request.truth_depths) or None)
    if commands is not None:
        commander = Replay(commands)
    elif request.mode == "open-loop":
        commander = OpenLoop(plan)
    else:
        commander = ClosedLoop(plan, forecast, acceptance_m=0.5 * plan.cell_size_m)
    report = None if progress is None else (lambda k, t: progress(t / max(plan.travel_time_s, 1.0)))
    run = fly(plan, truth, commander, dt=request.dt, progress=report)
    document = sim_document(plan, run, request.record())
    if replay is not None:
        document["replay_of"] = str(Path(replay).resolve())
    return plan, run, document


def write_simulation(plan: PlannedMission, run: SimRun, document: dict[str, Any], out: Path) -> list[Path]:
    from ..export.timing import mission_start
    from ..files import dumps, write_all
    from ..record.sim_mcap import write_sim_mcap
    from ..record.sim_rrd import write_sim_rrd

    start = mission_start(plan.start_time, None)
    text = dumps(document) + "\n"
    return write_all(out, [("sim.json", lambda p: p.write_text(text, encoding="utf-8")),
                           ("sim.mcap", lambda p: write_sim_mcap(plan, run, document, start, p)),
                           ("sim.rrd", lambda p: write_sim_rrd(plan, run, p))])
