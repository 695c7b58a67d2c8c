"""What the paper's experiments give back, typed: the report and the figures read these, results.json keeps them."""

from __future__ import annotations

from dataclasses import dataclass

MODES = ("strong", "middle", "weak")


@dataclass(frozen=True)
class Spread:
    """Repeated timings of one planner: the median and the range."""

    median_s: float
    min_s: float
    max_s: float

    @staticmethod
    def of(values: list[float]) -> Spread:
        """The spread of these timings."""
        import statistics

        return Spread(statistics.median(values), min(values), max(values))


@dataclass(frozen=True)
class PlanningTime:
    """Figure 11 on one map: A*, the neural grid on both schedules and scipy's Dijkstra."""

    map: str
    cells: int
    neural_sweeps: int | None
    neural_paper_iterations: int | None
    astar: Spread
    neural: Spread  # the sweep schedule
    neural_paper: Spread  # the paper's synchronous update
    scipy: Spread


@dataclass(frozen=True)
class ModeTimes:
    """One map in one current mode: the optimal travel time on 8 moves by both planners, and by move set (None:
    no way through)."""

    astar_s: float | None
    neural_s: float | None
    by_moves: dict[int, float | None]


@dataclass(frozen=True)
class TravelTime:
    """Figure 12 on one map: the three current modes."""

    map: str
    strong: ModeTimes
    middle: ModeTimes
    weak: ModeTimes

    def mode(self, name: str) -> ModeTimes:
        """The times of the mode named strong, middle or weak."""
        return {"strong": self.strong, "middle": self.middle, "weak": self.weak}[name]


@dataclass(frozen=True)
class Ties:
    """The traditional A*'s answer under every tie-break among the shortest routes."""

    routes: int
    feasible: int
    min_s: float | None
    max_s: float | None
    distance_km: float | None


@dataclass(frozen=True)
class Table1Row:
    """One route of Table 1: the improved and the traditional A*, and the paper's numbers."""

    start: tuple[int, int]
    goal: tuple[int, int]
    improved_s: float
    improved_km: float
    traditional_s: float | None
    traditional_km: float
    traditional_feasible: bool
    traditional_infeasible_step: int | None
    improved_cells: list[list[int]]
    traditional_cells: list[list[int]]
    ties: Ties
    paper_traditional_s: float | None
    paper_improved_s: float


@dataclass(frozen=True)
class WaypointsResult:
    """Figure 13: the 71×158 map's path cut into glide cycles by the paper's rule."""

    map: str
    inflection_points: int
    waypoints: int
    max_dive_depth_m: float
    min_dive_depth_m: float
    travel_time_s: float | None = None  # the paper gives none


PAPER_WAYPOINTS = WaypointsResult(map="71x158", inflection_points=23, waypoints=46, max_dive_depth_m=848.5281,
                                  min_dive_depth_m=200.0)


@dataclass(frozen=True)
class BankResult:
    """Figure 13's route again over a shallow bank: how the dives follow the seabed."""

    bank_depth_m: float
    bank_radius_cells: int
    bank_flank_m: float
    waypoints_without_bank: int
    waypoints_with_bank: int
    min_dive_depth_m: float
    max_dive_depth_m: float
    cycles_shallower_than_bank_top: int
    bottom_clearance_m: float
    least_water_under_the_sawtooth_m: float


@dataclass(frozen=True)
class DemoRun:
    """The demo planned on its first day alone and through both days, on one move set, its route refined to any
    heading or as the graph gives it."""

    neighbours: int
    refined: bool
    static_s: float
    time_varying_s: float
    fifo_holds: bool | None
    snapshots: int


@dataclass(frozen=True)
class DemoTimeVarying:
    """The demo through time-varying currents: the files and a run per move set."""

    files: str
    rows: tuple[DemoRun, ...]


@dataclass(frozen=True)
class SeabedRange:
    """How deep the paper's maps are."""

    min_m: float
    max_m: float


@dataclass(frozen=True)
class Machine:
    """What the timings ran on."""

    python: str
    platform: str
    processor: str
    cpus: str
    glidermission: str
    numpy: str
    scipy: str
    numba: str


@dataclass(frozen=True)
class OptimumRow:
    """One field of the continuous-optimum table: the reference time and each planner's mission time (None:
    called infeasible)."""

    field: str
    reference: str
    reference_s: float
    moves8_s: float | None
    moves16_s: float | None
    moves32_s: float | None
    refined_s: float | None
    levelset_s: float | None


@dataclass(frozen=True)
class ExperimentResults:
    """Every experiment of the paper."""

    machine: Machine
    repeats: int
    planning_time: tuple[PlanningTime, ...]
    travel_time: tuple[TravelTime, ...]
    table1: tuple[Table1Row, ...]
    waypoints: WaypointsResult
    seabed: SeabedRange
    bank: BankResult
    demo_time_varying: DemoTimeVarying
    continuous: tuple[OptimumRow, ...]
