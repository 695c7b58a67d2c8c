"""`glidermission experiment paper`: the paper's figures 7, 11, 12 and 13 and its Table 1, on our maps."""

from __future__ import annotations

import os
import platform
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import PlanningError
from ..ocean.build import load_environment
from ..ocean.gridmap import GridMap
from ..plan import PlannerSpec, plan_path
from ..plan.cellpath import inflection_indices
from ..plan.moves import NEIGHBOURHOODS
from ..resources import bundled
from ..travel import plan_mission
from ..usecases.spec import CURRENT_MODES, MissionSpec, load_mission
from .continuous import continuous_optimum
from .reference import dijkstra_time
from .results import (
    MODES,
    BankResult,
    DemoRun,
    DemoTimeVarying,
    ExperimentResults,
    Machine,
    ModeTimes,
    PlanningTime,
    SeabedRange,
    Spread,
    Table1Row,
    TravelTime,
    WaypointsResult,
)
from .ties import shortest_distance_ties

TABLE1_MAP = "18x38"
TABLE1_ROUTES = [((0, 0), (19, 16)), ((25, 7), (14, 7)), ((0, 16), (19, 16))]
WAYPOINT_MAP = "71x158"


@dataclass(frozen=True)
class Scenario:
    """One of the paper's maps: its mission settings and its grid (strong mode), read once."""

    name: str
    spec: MissionSpec
    grid: GridMap

    @property
    def speed(self) -> float:
        return self.spec.vehicle.speed_mps

    @property
    def start(self) -> tuple[int, int]:
        return self.spec.route.start.cell

    @property
    def goal(self) -> tuple[int, int]:
        return self.spec.route.goal.cell


def paper_scenarios() -> list[Scenario]:
    """The paper's ten maps, smallest first, each with its mission and grid."""
    found = []
    for entry in sorted(bundled("paper").glob("*.toml")):
        spec = load_mission(entry)
        found.append(Scenario(entry.stem, spec, load_environment(spec.environment, spec.vehicle.speed_mps,
                                                                      spec.vehicle.min_water_m)))
    return sorted(found, key=lambda sc: sc.grid.rows * sc.grid.cols)


def _plan(grid, start, goal, speed, algorithm: str, neighbours: int = 8, schedule: str = "sweep"):
    return plan_path(grid, start, goal, speed, PlannerSpec(algorithm=algorithm, neighbours=neighbours,
                                                           refine=False, neural_schedule=schedule))


def _timings(grid, start, goal, speed, algorithm: str, repeats: int,
             schedule: str = "sweep") -> tuple[list[float], int | None]:
    paths = [_plan(grid, start, goal, speed, algorithm, schedule=schedule) for _ in range(repeats)]
    return [p.runtime_s for p in paths], paths[0].iterations


def planning_times(scenarios: list[Scenario], repeats: int) -> tuple[PlanningTime, ...]:
    """Figure 11: A*, the neural grid on both schedules and scipy's Dijkstra, with the neural iterations."""
    rows = []
    for sc in scenarios:
        name, grid, start, goal, speed = sc.name, sc.grid, sc.start, sc.goal, sc.speed
        astar, _ = _timings(grid, start, goal, speed, "astar", repeats)
        neural, sweeps = _timings(grid, start, goal, speed, "neural", repeats)
        synchronous, iterations = _timings(grid, start, goal, speed, "neural", repeats, "paper")
        reference = [dijkstra_time(grid, start, goal, speed)[1] for _ in range(repeats)]
        rows.append(PlanningTime(map=name, cells=grid.rows * grid.cols, neural_sweeps=sweeps,
                                 neural_paper_iterations=iterations, astar=Spread.of(astar), neural=Spread.of(neural),
                                 neural_paper=Spread.of(synchronous), scipy=Spread.of(reference)))
    return tuple(rows)


def travel_times(scenarios: list[Scenario]) -> tuple[TravelTime, ...]:
    """Optimal travel time per map and current mode on 8, 16 and 32 moves; both planners and scipy's Dijkstra on
    the same graph must agree on every one (the run stops if they do not)."""
    rows = []
    for sc in scenarios:
        modes = {}
        for mode in MODES:
            grid = sc.grid.with_current_ratio(CURRENT_MODES[mode], sc.speed)
            by_moves: dict[int, float | None] = {}
            for n in NEIGHBOURHOODS:
                try:
                    a = _plan(grid, sc.start, sc.goal, sc.speed, "astar", n).travel_time_s
                    b = _plan(grid, sc.start, sc.goal, sc.speed, "neural", n).travel_time_s
                    best, _ = dijkstra_time(grid, sc.start, sc.goal, sc.speed, n)
                except PlanningError:
                    a = b = best = None
                if a is not None and not (abs(a - b) <= 1e-9 * a and abs(a - best) <= 1e-9 * a):
                    raise AssertionError(f"{sc.name} {mode} {n} moves: astar {a}, neural {b} and Dijkstra {best} "
                                         "disagree")
                by_moves[n] = a
            modes[mode] = ModeTimes(astar_s=by_moves[8], neural_s=by_moves[8], by_moves=by_moves)
        rows.append(TravelTime(sc.name, **modes))
    return tuple(rows)


def _named(scenarios: list[Scenario], name: str) -> Scenario:
    return next(sc for sc in scenarios if sc.name == name)


TABLE1_PAPER = [(None, 45_973.0), (16_462.0, 13_196.0), (35_565.0, 30_091.0)]  # (traditional, improved) s


def table1(scenarios: list[Scenario]) -> tuple[Table1Row, ...]:
    """Table 1, with what the traditional A*'s answer would be under every tie-break among shortest routes."""
    sc = _named(scenarios, TABLE1_MAP)
    rows = []
    for (start, goal), (paper_traditional, paper_improved) in zip(TABLE1_ROUTES, TABLE1_PAPER):
        improved = _plan(sc.grid, start, goal, sc.speed, "astar")
        traditional = _plan(sc.grid, start, goal, sc.speed, "astar-distance")
        ties = shortest_distance_ties(sc.grid, start, goal, sc.speed)
        rows.append(Table1Row(start=tuple(start), goal=tuple(goal), improved_s=improved.travel_time_s,
                              improved_km=improved.distance_m / 1000, traditional_s=traditional.travel_time_s,
                              traditional_km=traditional.distance_m / 1000, traditional_feasible=traditional.feasible,
                              traditional_infeasible_step=traditional.infeasible_step,
                              improved_cells=improved.cells.tolist(), traditional_cells=traditional.cells.tolist(),
                              ties=ties, paper_traditional_s=paper_traditional, paper_improved_s=paper_improved))
    return tuple(rows)


def waypoints(scenarios: list[Scenario]):
    """Figure 13's waypoints: the 71×158 map's path cut into glide cycles by the paper's rule."""
    sc = _named(scenarios, WAYPOINT_MAP)
    grid = sc.grid
    path = _plan(grid, sc.start, sc.goal, sc.speed, "neural")
    mission = plan_mission(grid, path, sc.spec.vehicle)  # the paper's rule: h/f over the ground
    dives = mission.waypoints.dive_depth_m[:-1]
    result = WaypointsResult(map=WAYPOINT_MAP, inflection_points=len(inflection_indices(path.cells)),
                             waypoints=len(mission.waypoints), max_dive_depth_m=float(dives.max()),
                             min_dive_depth_m=float(dives.min()), travel_time_s=path.travel_time_s)
    return result, grid, mission


BANK_DEPTH_M = 150.0  # the top of the shallow bank laid across the 71x158 route
BANK_RADIUS_CELLS = 6
BANK_FLANK_M = 300.0  # per cell, down to the map's own seabed


def seabed_range(scenarios: list[Scenario]) -> SeabedRange:
    """How deep the paper's maps are: where all water is deeper than λ, no dive is ever cut by the seabed."""
    depths = np.concatenate([sc.grid.depth[sc.grid.water] for sc in scenarios])
    return SeabedRange(min_m=float(depths.min()), max_m=float(depths.max()))


def with_bank(grid: GridMap, centre: tuple[int, int]) -> GridMap:
    """The grid with a round shallow bank: a plateau at BANK_DEPTH_M, its flanks falling BANK_FLANK_M per cell."""
    from dataclasses import replace

    yy, xx = np.mgrid[0:grid.rows, 0:grid.cols]
    r = np.hypot(xx - centre[0], yy - centre[1])
    bank = BANK_DEPTH_M + BANK_FLANK_M * np.maximum(r - BANK_RADIUS_CELLS, 0.0)
    return replace(grid, depth=np.where(grid.water, np.minimum(grid.depth, bank), grid.depth))


def clearance(grid: GridMap, mission) -> float:
    """The least water under the flown sawtooth, from the grid's cells (the seabed check, recomputed)."""
    t = mission.trajectory
    col, row = grid.cells_at(t.x_m, t.y_m)
    return float(np.min(grid.depth[row, col] - t.z_m))


def bank_run(scenarios: list[Scenario]):
    """Figure 13's route again with a shallow bank across its middle, so that the seabed logic shows."""
    sc = _named(scenarios, WAYPOINT_MAP)
    path = _plan(sc.grid, sc.start, sc.goal, sc.speed, "neural")
    grid = with_bank(sc.grid, tuple(int(c) for c in path.cells[len(path.cells) // 2]))
    deep = plan_mission(sc.grid, path, sc.spec.vehicle)
    shallow = plan_mission(grid, path, sc.spec.vehicle)
    dives = shallow.waypoints.dive_depth_m[:-1]
    result = BankResult(bank_depth_m=BANK_DEPTH_M, bank_radius_cells=BANK_RADIUS_CELLS, bank_flank_m=BANK_FLANK_M,
                        waypoints_without_bank=len(deep.waypoints), waypoints_with_bank=len(shallow.waypoints),
                        min_dive_depth_m=float(dives.min()), max_dive_depth_m=float(dives.max()),
                        cycles_shallower_than_bank_top=int(np.sum(dives <= BANK_DEPTH_M)),
                        bottom_clearance_m=sc.spec.vehicle.bottom_clearance_m,
                        least_water_under_the_sawtooth_m=clearance(grid, shallow))
    return result, grid, shallow


def demo_time_varying() -> DemoTimeVarying:
    """The demo planned on its first OSCAR day alone, and through both days as one forecast: the paper's 8 moves,
    32 moves, and 32 moves refined (the default)."""
    from dataclasses import replace

    from ..resources import demo_mission
    from ..usecases.planning import plan

    base = load_mission(demo_mission())
    env = base.environment
    both = replace(env, currents=Path(str(env.currents).replace("20160126", "2016*")), time_varying=True,
                   time=None)
    rows = []
    for moves, refined in ((8, False), (32, False), (32, True)):
        planner = replace(base.planner, neighbours=moves, refine=refined)
        static = plan(replace(base, planner=planner))
        varying = plan(replace(base, planner=planner, environment=both))
        rows.append(DemoRun(neighbours=moves, refined=refined, static_s=static.path.travel_time_s,
                            time_varying_s=varying.path.travel_time_s,
                            fifo_holds=None if varying.path.fifo is None else varying.path.fifo.holds,
                            snapshots=len(varying.grid.series) if varying.grid.series is not None else 1))
    return DemoTimeVarying(files=both.currents.name, rows=tuple(rows))


def machine() -> Machine:
    """What the timings ran on, so a reader can weigh them."""
    import numba
    import scipy

    return Machine(python=platform.python_version(), platform=platform.platform(), processor=platform.machine(),
                   cpus=str(os.cpu_count()), glidermission=__version__, numpy=np.__version__,
                   scipy=scipy.__version__, numba=numba.__version__)


def run(out: Path, repeats: int = 5, log=print) -> ExperimentResults:
    """Every experiment of the paper, with the results a report is written from."""
    from ..errors import OptionError
    from ..files import check_folder, dumps, write_all
    from . import figures
    from .report import markdown
    from .results_json import results_document

    if repeats < 1:
        raise OptionError("--repeats must be at least 1")
    check_folder(out)
    scenarios = paper_scenarios()
    log(f"planning times on {len(scenarios)} maps, {repeats} repetitions ...")
    timing = planning_times(scenarios, repeats)
    log("travel times in the strong, middle and weak current modes ...")
    travel = travel_times(scenarios)
    log("traditional vs improved A* (Table 1) ...")
    t1 = table1(scenarios)
    log("waypoints on the 71x158 map, and with a shallow bank ...")
    wp, wp_grid, wp_mission = waypoints(scenarios)
    bank, bank_grid, bank_mission = bank_run(scenarios)
    log("the demo, static and through both OSCAR days ...")
    demo = demo_time_varying()
    log("the default plan against the continuous optimum ...")
    results = ExperimentResults(machine=machine(), repeats=repeats, planning_time=timing, travel_time=travel,
                                table1=t1, waypoints=wp, seabed=seabed_range(scenarios), bank=bank,
                                demo_time_varying=demo, continuous=continuous_optimum())
    table1_grid = _named(scenarios, TABLE1_MAP).grid
    text = markdown(results)
    document = results_document(results)
    jobs = [("results.json", lambda p: p.write_text(dumps(document) + "\n", encoding="utf-8")),
            ("report.md", lambda p: p.write_text(text, encoding="utf-8")),
            ("planning_time.png", lambda p: figures.planning_time(timing, p)),
            ("travel_time.png", lambda p: figures.travel_time(travel, p)),
            ("table1_routes.png", lambda p: figures.table1_routes(table1_grid, t1, p)),
            ("sawtooth_71x158.png", lambda p: figures.sawtooth(wp_grid, wp_mission, bank_grid, bank_mission,
                                                                     BANK_DEPTH_M, p))]
    write_all(out, jobs)
    log(text)
    return results
