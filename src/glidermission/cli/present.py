"""What the commands print: results read by attribute, in the words of the README (glide cycles, waypoints,
MAVLink items)."""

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


def simulation_lines(sim, written: list[Path]) -> list[str]:
    """A simulated run against its plan: outcome, cycles flown, time, events, re-plans and the files."""
    run, planned = sim.run, sim.package.mission
    lines = [f"{run.outcome}: {'arrived' if run.arrived else 'did not arrive'}, final error "
             f"{run.final_error_m:.0f} m, {plural(len(run.surfacings) - 1, 'glide cycle')} flown (planned "
             f"{len(planned.waypoints) - 1}) in {format_duration(run.duration_s)} (planned "
             f"{format_duration(planned.travel_time_s)})"]
    lines += [f"  event: {event.message}" for event in run.events]
    if sim.replans:
        made = [r for r in sim.replans if r.travel_time_s is not None]
        used = sorted({r.forecast for r in made})
        lines.append(f"  re-planned {len(made)} times ({len(sim.replans) - len(made)} kept the route), with "
                     f"{', '.join(used) or 'no forecast'}")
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
