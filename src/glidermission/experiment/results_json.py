"""results.json, the codec of the paper's experiments: one writer and one reader, side by side."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path
from typing import Any

from ..errors import InputFileError
from ..files import MB, loads, read_text
from .results import (
    MODES,
    PAPER_WAYPOINTS,
    BankResult,
    DemoRun,
    DemoTimeVarying,
    ExperimentResults,
    Machine,
    ModeTimes,
    OptimumRow,
    PlanningTime,
    SeabedRange,
    Spread,
    Table1Row,
    Ties,
    TravelTime,
    WaypointsResult,
)

SERIES = ("astar", "neural", "neural_paper", "scipy")


def _planning(row: PlanningTime) -> dict[str, Any]:
    out: dict[str, Any] = {"map": row.map, "cells": row.cells, "neural_sweeps": row.neural_sweeps,
                           "neural_paper_iterations": row.neural_paper_iterations}
    for label in SERIES:
        spread: Spread = getattr(row, label)
        out.update({f"{label}_median_s": spread.median_s, f"{label}_min_s": spread.min_s,
                    f"{label}_max_s": spread.max_s})
    return out


def _mode(m: ModeTimes) -> dict[str, Any]:
    return {"astar_s": m.astar_s, "neural_s": m.neural_s, "by_moves": {str(n): t for n, t in m.by_moves.items()}}


def _table1(row: Table1Row) -> dict[str, Any]:
    out = asdict(row)
    out["start"], out["goal"] = list(row.start), list(row.goal)
    out["paper"] = {"traditional_s": out.pop("paper_traditional_s"), "improved_s": out.pop("paper_improved_s")}
    return out


def results_document(r: ExperimentResults) -> dict[str, Any]:
    """results.json as data."""
    return {"machine": asdict(r.machine), "repeats": r.repeats,
            "planning_time": [_planning(row) for row in r.planning_time],
            "travel_time": [{"map": row.map, **{mode: _mode(row.mode(mode)) for mode in MODES}}
                            for row in r.travel_time],
            "table1": [_table1(row) for row in r.table1],
            "waypoints": {**asdict(r.waypoints), "paper": {k: v for k, v in asdict(PAPER_WAYPOINTS).items()
                                                           if k not in ("map", "travel_time_s")}},
            "seabed": asdict(r.seabed), "bank": asdict(r.bank),
            "demo_time_varying": {"files": r.demo_time_varying.files,
                                  "rows": [asdict(d) for d in r.demo_time_varying.rows]},
            "continuous": [asdict(row) for row in r.continuous]}


def _spread(row: dict[str, Any], label: str) -> Spread:
    return Spread(row[f"{label}_median_s"], row[f"{label}_min_s"], row[f"{label}_max_s"])


def _mode_times(d: dict[str, Any]) -> ModeTimes:
    return ModeTimes(d["astar_s"], d["neural_s"], {int(n): t for n, t in d["by_moves"].items()})


def _row(d: dict[str, Any]) -> Table1Row:
    d = dict(d)
    paper = d.pop("paper")
    return Table1Row(**{**d, "start": tuple(d["start"]), "goal": tuple(d["goal"]), "ties": Ties(**d["ties"]),
                        "paper_traditional_s": paper["traditional_s"], "paper_improved_s": paper["improved_s"]})


def read_results(path: Path) -> ExperimentResults:
    """results.json read back, refused with one line when it is not one."""
    path = Path(path)
    try:
        doc = loads(read_text(path, 64 * MB, "results.json"))
        waypoints = {k: v for k, v in doc["waypoints"].items() if k != "paper"}
        demo = doc["demo_time_varying"]
        return ExperimentResults(
            machine=Machine(**doc["machine"]), repeats=doc["repeats"],
            planning_time=tuple(PlanningTime(row["map"], row["cells"], row["neural_sweeps"],
                                             row["neural_paper_iterations"],
                                             *(_spread(row, label) for label in SERIES))
                                for row in doc["planning_time"]),
            travel_time=tuple(TravelTime(row["map"], *(_mode_times(row[mode]) for mode in MODES))
                              for row in doc["travel_time"]),
            table1=tuple(_row(d) for d in doc["table1"]), waypoints=WaypointsResult(**waypoints),
            seabed=SeabedRange(**doc["seabed"]), bank=BankResult(**doc["bank"]),
            demo_time_varying=DemoTimeVarying(demo["files"], tuple(DemoRun(**d) for d in demo["rows"])),
            continuous=tuple(OptimumRow(**row) for row in doc["continuous"]))
    except FileNotFoundError:
        raise InputFileError(f"{path}: no such results.json") from None
    except (OSError, KeyError, TypeError, ValueError) as exc:  # JSONDecodeError is a ValueError
        raise InputFileError(f"{path}: not a results.json written by 'glidermission experiment paper' ({exc})") \
            from None
