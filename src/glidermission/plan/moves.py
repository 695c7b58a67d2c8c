"""The move sets of the planners and how a move is timed: the paper's 8 moves, or 16/32 on the piecewise model.

A move is tabulated once as data the compiled kernels read: the pieces it is timed on (cell offset from
the origin and length in cells) and the cells that must be water for it to be made.

- 8 moves, the paper's model: one piece, the whole move flown with the origin cell's current; the target
  cell must be water and a diagonal may not cut a corner past land.
- 16 or 32 moves, the piecewise model: the straight segment between the two cell centres, cut where it
  crosses cell boundaries, each piece flown with the current of the cell it lies in; every cell it passes
  through must be water, and where it passes exactly through a cell corner, so must the two other cells
  at that corner.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from functools import cache

import numpy as np

from ..errors import OptionError

NEIGHBOURHOODS = (8, 16, 32)
PAPER = ((1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1))  # θ = 0°, 45°, …, 315°
KNIGHT = ((1, 2), (2, 1))
LONG = ((1, 3), (3, 1), (2, 3), (3, 2))


@dataclass(frozen=True)
class Moves:
    """One neighbourhood: rows first .. first + count of the tables below; move k of it is row first + k."""

    count: int
    first: int
    dx: np.ndarray
    dy: np.ndarray
    length: np.ndarray  # cells
    ex: np.ndarray
    ey: np.ndarray

    def index(self, dx: int, dy: int) -> int:
        hits = np.flatnonzero((self.dx == dx) & (self.dy == dy))
        return int(hits[0]) if hits.size else -1

    def pieces(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cell offsets and lengths (cells) of move k's pieces."""
        row, n = self.first + k, PIECES[self.first + k]
        return PIECE_OX[row, :n], PIECE_OY[row, :n], PIECE_LEN[row, :n]

    def water_cells(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Offsets of the cells that must be water for move k (its target and every cell it passes or touches)."""
        row, n = self.first + k, WATERS[self.first + k]
        return WATER_OX[row, :n], WATER_OY[row, :n]


def _ring(kinds: tuple[tuple[int, int], ...]) -> list[tuple[int, int]]:
    return sorted({(sx * a, sy * b) for a, b in kinds for sx in (1, -1) for sy in (1, -1)},
                  key=lambda d: math.atan2(d[1], d[0]) % (2 * math.pi))


def offsets(n: int) -> list[tuple[int, int]]:
    """The moves (dx columns east, dy rows north): the paper's 8 in its order, then (±1,±2), (±2,±1), then the
    32-set's (±1,±3), (±3,±1), (±2,±3), (±3,±2), each ring counter-clockwise from east."""
    return list(PAPER) + (_ring(KNIGHT) if n >= 16 else []) + (_ring(LONG) if n == 32 else [])


def cut(dx: int, dy: int) -> tuple[list[tuple[int, int, float]], list[tuple[int, int]]]:
    """The segment from cell (0, 0)'s centre to cell (dx, dy)'s: its pieces (cell, length in cells), and the
    other two cells at every corner it passes exactly through."""
    ts = {Fraction(0), Fraction(1)}
    xs = {Fraction(2 * k + 1, 2 * dx) for k in range(min(0, dx), max(0, dx))}  # crossings of x = k + ½
    ys = {Fraction(2 * k + 1, 2 * dy) for k in range(min(0, dy), max(0, dy))}
    ts |= {t for t in xs | ys if 0 < t < 1}
    order = sorted(ts)
    length = math.hypot(dx, dy)
    pieces = []
    for a, b in zip(order[:-1], order[1:]):
        mid = (a + b) / 2
        pieces.append((math.floor(mid * dx + Fraction(1, 2)), math.floor(mid * dy + Fraction(1, 2)),
                       float(b - a) * length))
    corners = []
    for t in sorted(xs & ys):
        cx, cy = t * dx, t * dy  # a corner: both half-integers
        around = {(math.floor(cx + sx * Fraction(1, 2)), math.floor(cy + sy * Fraction(1, 2)))
                  for sx in (-1, 1) for sy in (-1, 1)}
        near = Fraction(1, 10**6)
        passed = {(math.floor((t + s) * dx + Fraction(1, 2)), math.floor((t + s) * dy + Fraction(1, 2)))
                  for s in (-near, near)}  # the cells just before and just after the corner
        corners += sorted(around - passed)
    return pieces, corners


def _rows() -> list[tuple[tuple[int, int], list[tuple[int, int, float]], list[tuple[int, int]]]]:
    """Every tabulated move: the paper's 8 first, then the piecewise 32 (whose first 16 are the 16-set)."""
    rows = []
    for dx, dy in PAPER:
        rows.append(((dx, dy), [(0, 0, math.hypot(dx, dy))], [(dx, dy)] + ([(dx, 0), (0, dy)] if dx and dy else [])))
    for dx, dy in offsets(32):
        cut_pieces, corners = cut(dx, dy)
        cells = [(px, py) for px, py, _ in cut_pieces if (px, py) != (0, 0)]
        rows.append(((dx, dy), cut_pieces, cells + [c for c in corners if c not in cells]))
    return rows


def _tables():
    rows = _rows()
    width_p = max(len(r[1]) for r in rows)
    width_w = max(len(r[2]) for r in rows)
    n = len(rows)
    pox, poy = np.zeros((n, width_p), dtype=np.int64), np.zeros((n, width_p), dtype=np.int64)
    plen = np.zeros((n, width_p), dtype=np.float64)
    wox, woy = np.zeros((n, width_w), dtype=np.int64), np.zeros((n, width_w), dtype=np.int64)
    for i, (_, pieces, water) in enumerate(rows):
        for j, (ox, oy, length) in enumerate(pieces):
            pox[i, j], poy[i, j], plen[i, j] = ox, oy, length
        for j, (ox, oy) in enumerate(water):
            wox[i, j], woy[i, j] = ox, oy
    dx = np.array([r[0][0] for r in rows], dtype=np.int64)
    dy = np.array([r[0][1] for r in rows], dtype=np.int64)
    return (dx, dy, np.array([len(r[1]) for r in rows], dtype=np.int64), pox, poy, plen,
            np.array([len(r[2]) for r in rows], dtype=np.int64), wox, woy)


# The tables the compiled kernels read as constants (row = move): direction, pieces, cells that must be water.
DX, DY, PIECES, PIECE_OX, PIECE_OY, PIECE_LEN, WATERS, WATER_OX, WATER_OY = _tables()
LENGTH = np.hypot(DX, DY).astype(np.float64)
EX = DX / LENGTH
EY = DY / LENGTH
FIRST = {8: 0, 16: 8, 32: 8}


@cache
def neighbourhood(n: int) -> Moves:
    """The moves of `n` (8: the paper's model; 16 or 32: the piecewise model)."""
    if n not in NEIGHBOURHOODS:
        raise OptionError(f"--neighbours must be 8, 16 or 32; got {n}")
    rows = slice(FIRST[n], FIRST[n] + n)
    return Moves(count=n, first=FIRST[n], dx=DX[rows], dy=DY[rows], length=LENGTH[rows], ex=EX[rows], ey=EY[rows])
