"""The heading problem: which heading and dive depth, flown open loop from one surfacing point, bring the
vehicle up at the next one, in the continuous field the simulator flies (bilinear between cell centres,
the currents of the cycle's time).

Solved by shooting with the simulator's own integrator: Newton on (heading, cycle length) with a
finite-difference Jacobian, at a coarse step first and polished at the simulator's step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..ocean.flow import FlowField
from ..ocean.sample import current_at
from .glide import SURFACED, glide_through

COARSE_DT = 60.0  # s: the Newton iterations
FINE_DT = 10.0  # s: the simulator's default step, for the last corrections and the miss
TOLERANCE = 1e-6  # of the chord: close enough (5 mm on a 5 km cycle)
ITERATIONS = 12


@dataclass(frozen=True)
class Cycle:
    """One solved glide cycle: what to command, what it does, and the track it flies (t, x, y, z)."""

    heading_deg: float
    dive_m: float
    duration_s: float
    miss_m: float  # where the command brings the vehicle up, from the target, at the simulator's step
    track: np.ndarray
    outcome: int  # glide.SURFACED, or why the cycle ended early


def _fly(flow: FlowField, seabed: np.ndarray, x: float, y: float, t: float, heading: float, length: float,
         ratio: float, vg: float, dt: float, water: bool, tops: tuple[float, float]) -> tuple[np.ndarray, int]:
    return glide_through(flow, seabed, x, y, t, heading, ratio * length + 0.5 * (tops[0] + tops[1]), ratio=ratio,
                         vg=vg, water=water, dt=dt, max_time=4.0 * length / max(vg, 1e-9) + 36000.0, tops=tops)


def landing(flow: FlowField, seabed: np.ndarray, x0: float, y0: float, t0: float, heading_deg: float,
            dive_m: float, vg: float, ratio: float, water: bool, tops: tuple[float, float] = (0.0, 0.0)
            ) -> tuple[float, float]:
    """Where a commanded cycle surfaces in `flow`, at the simulator's step: what a surfacing is measured
    against once its dive was cut short of the solved one."""
    length = (dive_m - 0.5 * (tops[0] + tops[1])) / ratio
    track, _ = _fly(flow, seabed, x0, y0, t0, math.radians(heading_deg), length, ratio, vg, FINE_DT, water, tops)
    return float(track[-1, 1]), float(track[-1, 2])


def first_guess(flow: FlowField, x0: float, y0: float, t0: float, x1: float, y1: float, vg: float,
                water: bool) -> tuple[float, float]:
    """(heading rad, cycle length m) from the velocity triangle with the current at the start."""
    dx, dy = x1 - x0, y1 - y0
    chord = math.hypot(dx, dy)
    cu, cv = current_at(flow.u, flow.v, flow.times_s, flow.depths_m, flow.x0, flow.y0, flow.cell, x0, y0, 0.0, t0,
                        flow.scale)
    ex, ey = dx / chord, dy / chord
    along = cu * ex + cv * ey
    disc = along * along - (cu * cu + cv * cv) + vg * vg
    speed = along + math.sqrt(disc) if disc >= 0 and along + math.sqrt(disc) > 0.05 * vg else vg
    heading = math.atan2(speed * ex - cu, speed * ey - cv)
    return heading, (vg * chord / speed) if water else chord


def solve_cycle(flow: FlowField, seabed: np.ndarray, x0: float, y0: float, t0: float, x1: float, y1: float,
                vg: float, ratio: float, water: bool, guess: tuple[float, float] | None = None,
                tops: tuple[float, float] = (0.0, 0.0)) -> Cycle:
    """The (heading, dive) whose open-loop cycle from (x0, y0) at t0 (at depth tops[0]) comes up at (x1, y1) (at
    depth tops[1]; 0: the surface)."""
    chord = math.hypot(x1 - x0, y1 - y0)
    heading, length = guess or first_guess(flow, x0, y0, t0, x1, y1, vg, water)
    target = np.array([x1, y1])

    def miss(h: float, f: float, dt: float) -> tuple[np.ndarray, np.ndarray, int]:
        track, code = _fly(flow, seabed, x0, y0, t0, h, f, ratio, vg, dt, water, tops)
        return track[-1, 1:3] - target, track, code

    jacobian = None
    flown = None  # the command and step of the last flight: the one at the simulator's step is not flown twice
    for dt in (COARSE_DT, FINE_DT):
        for _ in range(ITERATIONS if dt == COARSE_DT else 3):
            error, track, code = miss(heading, length, dt)
            flown = (heading, length, dt)
            if code != SURFACED or math.hypot(*error) <= TOLERANCE * chord:
                break
            if jacobian is None or dt == COARSE_DT:
                dh, df = 1e-4, 1e-4 * max(length, 1.0)
                eh = miss(heading + dh, length, dt)[0]
                ef = miss(heading, length + df, dt)[0]
                jacobian = np.column_stack([(eh - error) / dh, (ef - error) / df])
            try:
                step = np.linalg.solve(jacobian, -error)
            except np.linalg.LinAlgError:
                break
            scale = min(1.0, 0.5 * chord / max(abs(step[1]), 1e-9), 0.5 / max(abs(step[0]), 1e-9))
            heading += scale * step[0]
            length = max(length + scale * step[1], 1e-3 * chord)
        if code != SURFACED:
            break
    if flown != (heading, length, FINE_DT):
        error, track, code = miss(heading, length, FINE_DT)
    duration = float(track[-1, 0] - t0)
    return Cycle(heading_deg=math.degrees(heading) % 360.0, dive_m=ratio * length + 0.5 * (tops[0] + tops[1]),
                 duration_s=duration,
                 miss_m=float(math.hypot(*error)), track=track, outcome=int(code))


def seabed_under(flow: FlowField, track: np.ndarray, widen_cells: int = 0) -> np.ndarray:
    """The seabed each segment of a flown track (t, x, y, z) passes over: the shallowest water of every cell
    around both its ends (a point on a cell edge or corner sees all the cells that meet there), and of the cells
    up to `widen_cells` beyond them; land and outside the grid count as no water at all (−inf)."""
    ny, nx = flow.depth.shape
    w = int(widen_cells)
    fx = (track[:, 1] - flow.x0) / flow.cell + 0.5
    fy = (track[:, 2] - flow.y0) / flow.cell + 0.5
    corners = [(np.floor(fx + ox).astype(np.int64), np.floor(fy + oy).astype(np.int64))
               for ox in (-1e-6, 1e-6) for oy in (-1e-6, 1e-6)]
    x_lo = min(int(c[0].min()) for c in corners) - w - 1
    y_lo = min(int(c[1].min()) for c in corners) - w - 1
    x_hi = max(int(c[0].max()) for c in corners) + w + 2
    y_hi = max(int(c[1].max()) for c in corners) + w + 2
    window = np.full((y_hi - y_lo, x_hi - x_lo), -np.inf)  # the track's box, beyond the grid no water
    a, b = max(y_lo, 0), min(y_hi, ny)
    c, d = max(x_lo, 0), min(x_hi, nx)
    if a < b and c < d:
        part = flow.depth[a:b, c:d]
        window[a - y_lo:b - y_lo, c - x_lo:d - x_lo] = np.where(part > 0, part, -np.inf)
    around = window
    if w > 0:  # the seabed of the water nearby (land nearby is the solve's business: it beaches there)
        from scipy.ndimage import minimum_filter

        around = minimum_filter(np.where(np.isfinite(window), window, np.inf), size=2 * w + 1, mode="nearest")
    under = np.full(len(track), np.inf)
    for cx, cy in corners:
        under = np.minimum(under, np.minimum(window[cy - y_lo, cx - x_lo], around[cy - y_lo, cx - x_lo]))
    return np.minimum(under[:-1], under[1:]) if len(track) > 1 else under


def seabed_margin(flow: FlowField, track: np.ndarray, clearance: float) -> float:
    """How far a flown V stays above the seabed + clearance at worst (negative: it does not clear)."""
    deepest = np.maximum(track[:-1, 3], track[1:, 3]) if len(track) > 1 else track[:, 3]
    return float((seabed_under(flow, track) - clearance - deepest).min())
