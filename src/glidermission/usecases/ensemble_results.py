"""What an ensemble gives back: every member × departure, the statistics, and the most robust route."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime

import numpy as np

from ..ocean.snap import Snap
from ..plan import CellPath
from ..plan.zone_files import Zone
from ..travel.mission import Mission
from .ensemble_members import Member


@dataclass(frozen=True)
class MemberRun:
    """One member × departure: whether and how fast its own optimal route goes, and which worker planned it."""

    member: int
    depart_utc: str
    worker: str
    feasible: bool = False
    travel_time_s: float | None = None
    distance_m: float | None = None
    surfacings: int | None = None
    note: str = ""  # why there is no route
    cells: np.ndarray | None = None  # the route, (n, 2) cells


@dataclass(frozen=True)
class Percentiles:
    """P10, P50 and P90 of the travel times that arrive (None: none does)."""

    p10_s: float | None
    p50_s: float | None
    p90_s: float | None

    @staticmethod
    def of(values: list[float]) -> Percentiles:
        """The percentiles of these travel times."""
        if not values:
            return Percentiles(None, None, None)
        p10, p50, p90 = np.percentile(values, [10, 50, 90])
        return Percentiles(float(p10), float(p50), float(p90))


@dataclass(frozen=True)
class DepartureStats:
    """One departure over the ensemble: the share of members that get through and their travel times."""

    depart_utc: str
    feasible_share: float
    times: Percentiles


@dataclass(frozen=True)
class EnsembleSummary:
    """All runs together, each departure apart, and the departure with the best median."""

    runs: int
    feasible_share: float
    times: Percentiles
    departures: tuple[DepartureStats, ...]
    best_departure: str | None


@dataclass(frozen=True)
class Candidate:
    """A member's route flown through every member: in how many it arrives, and its worst arrival there."""

    member: int
    arrives_in: int
    worst_arrival_s: float | None


@dataclass(frozen=True)
class RobustChoice:
    """The most robust route: whose it is, at which departure, how it did, what it was chosen from, and the route
    itself (path and mission), so that its plan folder is written without planning it again."""

    name: str
    depart_utc: str
    members: int
    chosen: Candidate
    candidates: tuple[Candidate, ...]
    path: CellPath
    mission: Mission


@dataclass(frozen=True)
class EnsembleResult:
    """An ensemble's outcome: every member × departure, the statistics and the robust route."""

    members: list[Member]
    runs: list[MemberRun]
    departures: list[datetime]
    summary: EnsembleSummary
    robust: RobustChoice | None
    start: tuple[int, int]
    goal: tuple[int, int]
    zones: tuple[Zone, ...] = ()  # kept out of in every member
    vias: tuple[Snap, ...] = ()  # passed in order in every member
