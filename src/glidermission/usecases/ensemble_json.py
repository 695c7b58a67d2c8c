"""ensemble.json, the codec of an ensemble's result: one writer and one reader, side by side.

The reader gives back what a reviewer compares: every member × departure, the statistics and the robust choice
(its route is in the plan folder `robust/`, not here).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputFileError
from ..files import MB, loads, read_text
from ..timing import iso
from .ensemble_results import Candidate, DepartureStats, EnsembleResult, EnsembleSummary, MemberRun, Percentiles


@dataclass(frozen=True)
class RobustRecord:
    """The robust choice as ensemble.json keeps it: whose route, at which departure, and how the candidates did."""

    name: str
    depart_utc: str
    members: int
    chosen: Candidate
    candidates: tuple[Candidate, ...]


@dataclass(frozen=True)
class EnsembleRecord:
    """ensemble.json read back."""

    members: tuple[str, ...]
    departures: tuple[str, ...]
    start: tuple[int, int]
    goal: tuple[int, int]
    runs: tuple[MemberRun, ...]
    summary: EnsembleSummary
    robust: RobustRecord | None


def _times(p: Percentiles) -> dict[str, float | None]:
    return {"p10_s": p.p10_s, "p50_s": p.p50_s, "p90_s": p.p90_s}


def _percentiles(d: dict[str, Any]) -> Percentiles:
    return Percentiles(d["p10_s"], d["p50_s"], d["p90_s"])


def _run(r: MemberRun) -> dict[str, Any]:
    row = {"member": r.member, "depart_utc": r.depart_utc, "worker": r.worker, "feasible": r.feasible,
           "travel_time_s": r.travel_time_s, "distance_m": r.distance_m, "surfacings": r.surfacings, "note": r.note}
    if r.cells is not None:
        row["cells"] = np.asarray(r.cells).tolist()
    return row


def _candidate(c: Candidate) -> dict[str, Any]:
    return {"member": c.member, "arrives_in": c.arrives_in, "worst_arrival_s": c.worst_arrival_s}


def ensemble_document(result: EnsembleResult) -> dict[str, Any]:
    """ensemble.json as data."""
    s, r = result.summary, result.robust
    summary = {"runs": s.runs, "feasible_share": s.feasible_share, **_times(s.times),
               "departures": [{"depart_utc": d.depart_utc, "feasible_share": d.feasible_share, **_times(d.times)}
                              for d in s.departures],
               "best_departure": s.best_departure}
    robust = None if r is None else {"name": r.name, "depart_utc": r.depart_utc, "members": r.members,
                                     **_candidate(r.chosen), "candidates": [_candidate(c) for c in r.candidates]}
    return {"members": [m.name for m in result.members], "departures": [iso(d) for d in result.departures],
            "start_cell": list(result.start), "goal_cell": list(result.goal),
            "results": [_run(run) for run in result.runs], "summary": summary, "robust": robust}


def read_ensemble(path: Path) -> EnsembleRecord:
    """ensemble.json read back, refused with one line when it is not one."""
    path = Path(path)
    try:
        doc = loads(read_text(path, 64 * MB, "ensemble.json"))
        s = doc["summary"]
        runs = tuple(MemberRun(r["member"], r["depart_utc"], r["worker"], r["feasible"], r["travel_time_s"],
                               r["distance_m"], r["surfacings"], r["note"],
                               None if r.get("cells") is None else np.asarray(r["cells"], dtype=np.int64))
                     for r in doc["results"])
        summary = EnsembleSummary(s["runs"], s["feasible_share"], _percentiles(s),
                                  tuple(DepartureStats(d["depart_utc"], d["feasible_share"], _percentiles(d))
                                        for d in s["departures"]), s["best_departure"])
        r = doc["robust"]
        robust = None if r is None else RobustRecord(
            r["name"], r["depart_utc"], r["members"], Candidate(r["member"], r["arrives_in"], r["worst_arrival_s"]),
            tuple(Candidate(c["member"], c["arrives_in"], c["worst_arrival_s"]) for c in r["candidates"]))
        return EnsembleRecord(tuple(doc["members"]), tuple(doc["departures"]), tuple(doc["start_cell"]),
                              tuple(doc["goal_cell"]), runs, summary, robust)
    except FileNotFoundError:
        raise InputFileError(f"{path}: no such ensemble.json") from None
    except (OSError, KeyError, TypeError, ValueError) as exc:  # JSONDecodeError is a ValueError
        raise InputFileError(f"{path}: not an ensemble.json written by 'glidermission ensemble' ({exc})") from None
