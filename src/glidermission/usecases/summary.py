"""The results in words, as the commands print them (and a library user can): read by attribute, in the words of
the README (glide cycles, waypoints, MAVLink items)."""

from __future__ import annotations

from datetime import datetime, timedelta
from pathlib import Path


def plural(n: int, word: str) -> str:
    """'1 cycle', '2 cycles': every count the CLI prints."""
    return f"{n} {word}" + ("" if n == 1 else "s")


def latlon(lat: float, lon: float) -> str:
    """A position as a pilot reads it: hemispheres, not signs."""
    return f"{abs(lat):.5f}°{'N' if lat >= 0 else 'S'} {abs(lon):.5f}°{'E' if lon >= 0 else 'W'}"


def utc(start: datetime, seconds: float = 0.0) -> str:
    """An absolute time to the minute, for the summary lines."""
    return (start + timedelta(seconds=seconds)).strftime("%Y-%m-%d %H:%M UTC")


def format_duration(seconds: float) -> str:
    """Days and hours: missions last days, cycles hours."""
    days, rest = divmod(seconds, 86400.0)
    hours = rest / 3600.0
    return f"{int(days)} d {hours:.1f} h" if days else f"{hours:.2f} h"


def _constraint_lines(package) -> list[str]:
    """The zones kept out of and the stretches through the via points."""
    lines = []
    if package.zones:
        names = ", ".join(f"'{z.name}'" for z in package.zones)
        lines.append(f"  no-go zones {names}: {plural(package.grid.nogo_cells, 'cell')} kept out of the route")
    if package.vias:
        order = " (the fastest order)" if package.via_order == "best" else ""
        lines.append(f"  through {plural(len(package.vias), 'via point')}{order}:")
        lines += [f"    {s.to}: cell {s.end[0]},{s.end[1]}, departs +{format_duration(s.depart_s)}, arrives "
                  f"+{format_duration(s.arrive_s)}" for s in package.stretches]
    return lines


def plan_lines(package, written: list[Path], skipped: list[str]) -> list[str]:
    """A plan in the words of the README: the route, its ends, the sea it kept to, time and the files."""
    from ..export.mavlink_items import item_count

    path, grid, m = package.path, package.grid, package.mission
    lines = [f"{path.algorithm}: {plural(len(path.cells), 'cell')} on a {grid.cols}x{grid.rows} grid from cell "
             f"{package.start_cell[0]},{package.start_cell[1]} to cell {package.goal_cell[0]},{package.goal_cell[1]}"]
    if m is not None and m.waypoints.lat is not None:
        w = m.waypoints
        lines.append(f"  start {latlon(w.lat[0], w.lon[0])}, goal {latlon(w.lat[-1], w.lon[-1])} (cell centres)")
    for what, snap in (("start", package.start_snap), ("goal", package.goal_snap)):
        if snap is not None and snap.moved_from is not None:
            lines.append(f"  {what} moved {snap.distance_m / 1000:.1f} km off {snap.moved_from} to the nearest "
                         f"glidable cell {snap.cell[0]},{snap.cell[1]}")
    lines.append(f"  glidable water at least {grid.min_depth_m:g} m deep (bottom clearance + minimum dive): "
                 f"{plural(grid.too_shallow_cells, 'water cell')} too shallow, kept out of the route")
    lines += _constraint_lines(package)
    if grid.filled_cells:
        lines.append(f"  currents filled ({grid.fill}) into the product's coastal gap on "
                     f"{plural(grid.filled_cells, 'water cell')}")
    if path.feasible:
        lines.append(f"  travel time {format_duration(path.travel_time_s)} ({path.travel_time_s:.0f} s), "
                     f"distance {path.distance_m / 1000:.1f} km")
        if path.line is not None and path.algorithm != "levelset" and path.graph_time_s:
            lines.append(f"  refined to any heading: {100 * (1 - path.travel_time_s / path.graph_time_s):.2f} % "
                         f"sooner than the {path.neighbours}-move graph's route ({path.graph_time_s:.0f} s); "
                         f"{plural(len(path.line.turns) - 2, 'turn')}")
        elif path.algorithm == "levelset" and path.graph_time_s:
            why = "" if package.planner.algorithm == "levelset" else \
                f" ({package.planner.algorithm} found no way on {package.planner.neighbours} headings)"
            lines.append(f"  the level-set front reached the goal after {path.graph_time_s:.0f} s{why}; its route, "
                         f"flown, takes {path.travel_time_s:.0f} s")
    else:
        x, y = path.cells[path.infeasible_step]
        lines.append(f"  NOT FEASIBLE: step {path.infeasible_step} from cell {x},{y} cannot be travelled against "
                     f"the current; distance {path.distance_m / 1000:.1f} km")
    rounds = "iterations" if package.planner.neural_schedule == "paper" else "sweeps"
    extra = f", {path.iterations} {rounds}" if path.iterations is not None else ""
    lines.append(f"  planner runtime {path.runtime_s * 1000:.1f} ms, {path.expanded} cells expanded{extra}")
    if path.corridor_cells is not None:
        lines.append(f"  planned coarse to fine: on a grid 4x coarser, then in a corridor of "
                     f"{plural(path.corridor_cells, 'cell')} round that route "
                     f"({100 * path.corridor_cells / grid.glidable.sum():.0f} % of the glidable water)")
    lines += _forecast_lines(package)
    lines += [f"  departure {when}: " + ("no way through" if seconds is None else
                                        f"travel time {format_duration(seconds)}")
              for when, seconds in package.departures]
    if m is not None:
        shallowest, deepest = m.dive_range_m
        lines.append(f"  {plural(m.cycle_count, 'glide cycle')} on {plural(len(m.legs.bounds), 'leg')}, dive depth "
                     f"{shallowest:.1f}-{deepest:.1f} m; {item_count(m)} MAVLink mission items")
        lines += _schedule_lines(m)
        spent = f" and {format_duration(m.surface_time_s)} at the surface" if m.surface_time_s else ""
        lines.append(f"  departs {utc(package.start_time)}, arrives {utc(package.start_time, m.travel_time_s)} "
                     f"(after {format_duration(m.travel_time_s)}: glide cycles{spent})")
    lines += [f"  wrote {target}" for target in sorted(written, key=lambda p: p.name == "plan.rrd")]  # listed last
    lines += [f"  not written: {note}" for note in skipped]
    return lines


def _schedule_lines(m) -> list[str]:
    """When the vehicle comes up: every cycle (the paper's rule), or on the pilot's schedule."""
    g = m.glide
    if not g.scheduled:
        return [] if not g.surface_time else [f"  {format_duration(g.surface_time)} at the surface at each of "
                                              f"{plural(m.surfacings, 'surfacing')} on the way"]
    return [f"  surfaces {plural(m.surfacings, 'time')} on the way (at most every "
            f"{format_duration(g.surface_interval)}, {format_duration(g.surface_time)} there) and at the goal; "
            f"{plural(m.yos, 'yo')} underwater between {g.climb_depth_m:g} m and the dive depth"]


def _forecast_lines(package) -> list[str]:
    """Currents that change in time: the window, whether the mission outlasts it, and FIFO."""
    from ..timing import iso, mission_start

    series, path = package.grid.series, package.path
    if series is None:
        return []
    end = mission_start(series.t0, None)
    lines = [f"  currents: {len(series)} snapshots from {iso(end)} to {iso(end, series.end_s)}, departing "
             f"{iso(package.start_time)}"]
    if path.feasible and path.depart_s + path.travel_time_s > series.end_s:
        lines.append(f"  the mission outlasts the forecast by "
                     f"{format_duration(path.depart_s + path.travel_time_s - series.end_s)}: the currents are held "
                     "at the last snapshot")
    f = path.fifo
    if f is not None:
        lines.append(f"  FIFO holds on the {f.moves_checked} moves checked: the time-dependent A* is exact"
                     if f.holds else
                     f"  FIFO FAILS on {f.violations} of {f.moves_checked} moves checked (a later departure "
                     "arrives earlier, or a move opens by waiting): a plan that waits could be sooner")
    return lines


def grid_lines(grid, out: Path) -> list[str]:
    """A grid-map file written: its size, water, currents and time."""
    from ..timing import iso, mission_start

    when = grid.time or "n/a"
    if grid.series is not None:
        first = mission_start(grid.time, None)
        when = f"{len(grid.series)} snapshots from {iso(first)} to {iso(first, grid.series.end_s)}"
    lines = [f"{grid.cols}x{grid.rows} cells of {grid.cell_size_m:g} m, {grid.water.mean() * 100:.0f}% water, "
             f"max current {grid.max_current:.2f} m/s, time {when}"]
    if grid.filled_cells:
        lines.append(f"  currents filled ({grid.fill}) into the product's coastal gap on "
                     f"{plural(grid.filled_cells, 'water cell')}")
    return lines + [f"  wrote {out}"]


def glider_line(request) -> str:
    """A simulated glider listening."""
    return (f"simulated glider on {request.listen} (system 1, component 1), {request.world.cols}x{request.world.rows} "
            f"cells, speedup {request.speedup:g}{', signing on' if request.key else ''}; Ctrl-C stops it")


def simulation_lines(sim, written: list[Path]) -> list[str]:
    """A simulated run against its plan: outcome, cycles flown, time, events, re-plans and the files."""
    run, planned = sim.run, sim.package.mission
    lines = [f"{run.outcome}: {'arrived' if run.arrived else 'did not arrive'}, final error "
             f"{run.final_error_m:.0f} m, {plural(len(run.surfacings) - 1, 'glide cycle')} flown (planned "
             f"{len(planned.waypoints) - 1}) in {format_duration(run.duration_s)} (planned "
             f"{format_duration(planned.travel_time_s)})"]
    yos = sum(not s.surfaced for s in run.surfacings)
    if yos:
        lines.append(f"  {plural(len(run.surfacings) - 1 - yos, 'surfacing')} with a fix (the goal's included), "
                     f"{plural(yos, 'yo')} underwater on dead reckoning")
    lines += [f"  event: {event.message}" for event in run.events]
    if sim.replans:
        made = [r for r in sim.replans if r.travel_time_s is not None]
        used = sorted({r.forecast for r in made})
        lines.append(f"  re-planned {len(made)} times ({len(sim.replans) - len(made)} kept the route), with "
                     f"{', '.join(used) or 'no forecast'}")
    elif sim.request.replan is not None and sim.replay_of is None:
        lines.append("  no re-plan: " + ("none of the --forecast files was issued by the last surfacing"
                                         if sim.request.replan.forecasts else "no --forecast was given")
                     + "; the plan was flown closed loop")
    lines += [f"  wrote {path}" for path in written]
    return lines


def ensemble_lines(result, written: list[Path]) -> list[str]:
    """An ensemble in a few lines: feasibility and travel times, the workers, the best departure, the robust route."""
    s = result.summary
    times = (s.times.p10_s, s.times.p50_s, s.times.p90_s)
    lines = [f"{len(result.members)} members × {len(result.departures)} departures: "
             f"{100 * s.feasible_share:.0f}% feasible, travel time P10/P50/P90 "
             + "/".join("—" if t is None else format_duration(t) for t in times)]
    workers = sorted({r.worker for r in result.runs})
    lines.append(f"  on {len(workers)} workers; best departure {s.best_departure}")
    r = result.robust
    if r is not None:
        worst = r.chosen.worst_arrival_s
        lines.append(f"  most robust route: {r.name}'s, arrives in {r.chosen.arrives_in} of {r.members} members, "
                     "worst arrival there " + ("never (some member does not arrive)" if worst is None
                                               else format_duration(worst)))
    lines += [f"  wrote {target}" for target in written]
    return lines


class UploadPresenter:
    """What `upload` prints as it goes: the progress bar, the verified upload, a line per report of a followed
    mission (with an ETA after each surfacing, also into logs and pipes), then the summary."""

    def __init__(self, echo, make_bar):
        self.echo, self.make_bar = echo, make_bar
        self.bar = None  # made when the item count is known, closed when the upload is done
        self.sent = 0
        self.cycles = 0
        self.began = 0.0
        self.followed = False
        self.stage = "before the upload"  # how far it got: what an interruption leaves on the vehicle

    def events(self):
        """The upload's events (usecases.upload.UploadEvents), told by this presenter."""
        from .upload import UploadEvents

        return UploadEvents(progress=self.progress, uploaded=self.uploaded, started=self.started,
                            following=self.following, report=self.report, say=self.echo)

    def progress(self, done: int, total: int) -> None:
        """Items sent so far."""
        if self.bar is None:
            self.bar_context = self.make_bar(total)
            self.bar = self.bar_context.__enter__()
        self.bar.update(done - self.sent)
        self.sent = done
        self.stage = "during the upload"

    def close_bar(self) -> None:
        """The upload is over: no bar under the lines that follow."""
        if self.bar is not None:
            self.bar_context.__exit__(None, None, None)
            self.bar = None

    def uploaded(self, done, cycles: int) -> None:
        """The vehicle holds exactly the mission."""
        self.close_bar()
        self.stage = "held"
        self.echo(f"the vehicle holds exactly the mission: {plural(done.items, 'MAVLink mission item')} "
                  f"({plural(cycles, 'surfacing')}), uploaded in {done.seconds:.2f} s and read back")

    def started(self) -> None:
        """The mission was started."""
        self.stage = "started"
        self.echo("mission started")

    def interrupted(self, telemetry: Path) -> str:
        """The one line for a Ctrl-C: what the vehicle holds by then (it does not stop with the station)."""
        if self.followed:
            return f"interrupted; the vehicle flies on, and the telemetry so far is recorded to {telemetry}"
        return {"before the upload": "interrupted before the upload; the vehicle's mission is as it was",
                "during the upload": "interrupted during the upload, which the vehicle did not confirm: upload "
                                     "again before starting it",
                "held": "interrupted; the vehicle holds the mission, uploaded and verified, not started",
                "started": "interrupted; the vehicle holds the mission, uploaded and verified, and has started it",
                }[self.stage]

    def following(self, cycles: int, telemetry: Path) -> None:
        """The mission is followed from here."""
        import time

        self.cycles, self.began, self.followed = cycles, time.monotonic(), True
        self.echo(f"following the mission ({plural(cycles, 'surfacing')} to come); recording telemetry to {telemetry}")

    def report(self, reached: int, total: int, text: str) -> None:
        """One report of the vehicle's, with how long the rest should take after a surfacing (the total follows a
        re-plan)."""
        import time

        self.cycles = total
        line = f"  [{reached}/{self.cycles}] {text}"
        if text.startswith("surfaced") and 0 < reached < self.cycles:
            left = (time.monotonic() - self.began) / reached * (self.cycles - reached)
            line += f"; about {left / 60:.0f} min to go" if left >= 60 else f"; about {left:.0f} s to go"
        self.echo(line)

    def finished(self, flown, telemetry: Path) -> list[str]:
        """The lines after a followed mission."""
        if flown.last_word is None:
            return []
        lines = [] if flown.replans is None else [f"  re-planned {flown.replans} times"]
        return lines + [f"  telemetry recorded to {telemetry}"]
