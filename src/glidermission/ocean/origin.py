"""Which grid-map file a grid still is, so that a plan folder gets the file copied rather than encoded again.

Compressing a grid is the costly part of writing it: 40 s for a series of 240 snapshots over 2000 × 2000 cells,
more than its plan takes, although a plan made on a grid-map file (or on the grid cache) most often writes back
exactly what it read. A grid read whole from a file remembers the file and the objects it was read into; a grid
that still holds every one of them (a changed field, a window of the series, zones marked, currents rescaled are
new objects) is that file, as long as the file itself is unchanged.
"""

from __future__ import annotations

import shutil
import weakref
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

UNWRITTEN = frozenset({"min_depth_m", "origin"})  # fields a grid-map file does not keep


def file_stamp(path: Path) -> tuple[int, int, int]:
    """What a file is known by until it changes: inode, size, modification time."""
    st = path.stat()
    return st.st_ino, st.st_size, st.st_mtime_ns


def _held(value: Any) -> Any:
    """Arrays and series by identity, held weakly (a grid made from these must not keep them alive); the rest (None,
    numbers, strings) by value."""
    try:
        return weakref.ref(value)
    except TypeError:
        return value


def _gone() -> None:
    return None


@dataclass(frozen=True, eq=False)
class FileOrigin:
    """The grid-map file a grid was read from whole, its stamp then, and what each field was read into."""

    path: Path
    stamp: tuple[int, int, int]
    read: tuple[tuple[str, Any], ...]

    @classmethod
    def of(cls, path: Path, stamp: tuple[int, int, int], grid: Any) -> FileOrigin:
        return cls(path.absolute(), stamp, tuple((f.name, _held(getattr(grid, f.name))) for f in fields(grid)
                                      if f.name not in UNWRITTEN))

    def __reduce__(self) -> tuple:
        return _gone, ()  # another process holds copies, not these objects: its grid is no longer known to be the file

    def holds(self, grid: Any) -> bool:
        """Whether `grid` still holds every object (and value) read from the file."""
        for name, held in self.read:
            now = getattr(grid, name)
            if isinstance(held, weakref.ref):
                same = held() is now
            else:  # None, a number or a string then; an array now (zones marked) is not the same
                same = held is now or (type(held) is type(now) and held == now)
            if not same:
                return False
        return True

    def copy_to(self, grid: Any, path: Path) -> bool:
        """Copy the file to `path` when `grid` is still the file and the file is unchanged; False when it is not."""
        if not self.holds(grid):
            return False
        try:
            if file_stamp(self.path) != self.stamp:
                return False
            shutil.copyfile(self.path, path)
            return file_stamp(self.path) == self.stamp  # not changed while it was copied either
        except OSError:  # gone (a grid cache entry given back), or unreadable now: encode the grid instead
            return False
