"""Where the glide cycles of a route begin and end: at the turns where there is room, as few cycles between them
as the seabed allows, equal where they can be."""

from __future__ import annotations

import numpy as np

from ..plan.cellpath import Line


class Route:
    """The planned route's line, measured by the route clock (water frame: the planner's times) or by distance over
    the ground (ground frame)."""

    def __init__(self, line: Line, water: bool):
        self.x = line.x_m
        self.y = line.y_m
        steps = line.time_s if water else np.hypot(np.diff(self.x), np.diff(self.y))
        self.at = np.concatenate([[0.0], np.cumsum(steps)])

    def point(self, u: float) -> tuple[float, float]:
        return float(np.interp(u, self.at, self.x)), float(np.interp(u, self.at, self.y))

    def step(self, u: float) -> int:
        return int(np.clip(np.searchsorted(self.at, u, side="right") - 1, 0, len(self.at) - 2))

    def limit(self, limits: np.ndarray, a: float, b: float) -> float:
        """The tightest ε of the steps the stretch [a, b] runs along."""
        i, j = self.step(a), self.step(max(a, b - 1e-9 * max(1.0, b)))
        return float(limits[i:j + 1].min())


def surfacing_stops(route: Route, turns: np.ndarray, need: float, vias: tuple[int, ...] = ()) -> list[float]:
    """Where the vehicle must surface: at every turn, except where the stretch from the last stop is too short for
    one cycle of the minimum dive depth (the cycle then spans the turn); at every via point whatever its distance
    (a turn just before one gives way to it)."""
    stops, kept = [0.0], [True]
    end = route.at[-1]
    for i in turns[1:-1]:
        u = float(route.at[i])
        if i in vias:
            if not kept[-1] and u - stops[-1] < need:
                stops.pop()
                kept.pop()
            stops.append(u)
            kept.append(True)
        elif u - stops[-1] >= need and end - u >= need:
            stops.append(u)
            kept.append(False)
    stops.append(float(end))
    return stops


def longest(route: Route, limits: np.ndarray, u: float, b: float, per_metre: float) -> float:
    """The farthest end (≤ b) of a cycle from u whose dive fits the tightest ε of every step it runs along."""
    tightest = np.inf
    k = route.step(u)
    while True:
        start = max(route.at[k], u)
        with_k = min(tightest, limits[k])
        reach = u + with_k / per_metre
        if reach <= start + 1e-9 * max(1.0, start):  # this step's seabed stops the cycle before it
            return min(start, u + tightest / per_metre) if np.isfinite(tightest) else reach
        tightest = with_k
        end = min(route.at[k + 1], b)
        if reach < end or end >= b - 1e-9 * max(1.0, b):
            return min(reach, b)
        k += 1


def cycle_marks(route: Route, limits: np.ndarray, a: float, b: float, per_metre: float) -> list[float]:
    """Cycle boundaries along the stretch [a, b]: as few cycles as the seabed allows, equal where they can be.

    `per_metre` turns a stretch of the route measure into a dive depth (γ·Vg in the water frame, γ on the
    ground)."""
    greedy = [a]
    u = a
    while u < b - 1e-9 * max(1.0, b):
        greedy.append(longest(route, limits, u, b, per_metre))
        u = greedy[-1]
    n = len(greedy) - 1

    def fits(marks: list[float]) -> bool:
        return all((q - p) * per_metre <= route.limit(limits, p, q) + 1e-9 for p, q in zip(marks[:-1], marks[1:]))

    for k in range(n, 1, -1):  # the greedy leaves a short last cycle: share the end among as many as fit
        tail = list(np.linspace(greedy[n - k], b, k + 1))
        if fits(tail):
            return greedy[:n - k] + tail
    return greedy
