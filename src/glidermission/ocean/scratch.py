"""A forecast series kept in a scratch file mapped into memory, so that a month of hourly snapshots need not fit.

The planners read the mapping as any array: a page comes in when a search first touches it, so only the snapshots
the search front needs are resident. A pass over every snapshot (the water mask, the heuristic's bound, writing the
grid file) gives each snapshot's pages back when it is done with them. The file is unlinked as soon as it is made
and its blocks are reserved first: nothing is left behind when the process ends, however it ends, and a full disk
is one clear error rather than a crash while the pages are written.
"""

from __future__ import annotations

import mmap
import os
import shutil
import tempfile

import numpy as np

from ..errors import OptionError
from .memory import human

BYTES_PER_CELL_SNAPSHOT = 4  # int16 u and v


def scratch_dir() -> str:
    """Where series are kept: the system's temporary directory ($TMPDIR)."""
    return tempfile.gettempdir()


def check_disk(cells: int, snapshots: int) -> None:
    """Refuse, before anything is read, a series the scratch directory has no room for."""
    need = cells * snapshots * BYTES_PER_CELL_SNAPSHOT
    where = scratch_dir()
    free = shutil.disk_usage(where).free
    if need > free:
        raise OptionError(f"{snapshots} snapshots of {cells:,} cells need {human(need)} of scratch space in {where}, "
                          f"which has {human(free)} free; set TMPDIR to a disk with room, or choose a shorter time "
                          "window (--time START/END) or a coarser --cell-size")


class Scratch:
    """Packed u and v[time, y, x] (int16) in one unlinked scratch file."""

    def __init__(self, shape: tuple[int, int, int]) -> None:
        count = int(np.prod(shape))
        size = count * BYTES_PER_CELL_SNAPSHOT
        try:
            with tempfile.TemporaryFile(prefix="glidermission-series-", dir=scratch_dir()) as f:
                if hasattr(os, "posix_fallocate"):
                    os.posix_fallocate(f.fileno(), 0, size)
                else:  # no way to reserve the blocks here: check_disk looked for the room first
                    f.truncate(size)
                self._map = mmap.mmap(f.fileno(), size)  # holds its own handle on the file
        except OSError as exc:
            raise OptionError(f"cannot keep {human(size)} of currents in {scratch_dir()} ({exc.strerror}); set "
                              "TMPDIR to a writable disk with room, or choose a shorter time window (--time START/END)"
                              ) from None
        if hasattr(mmap, "MADV_RANDOM"):  # a search reads a row here and there: no read-ahead of the neighbours
            self._map.madvise(mmap.MADV_RANDOM)
        flat = np.frombuffer(self._map, dtype=np.int16)
        self._base = flat.ctypes.data
        self._size = size
        self.u = flat[:count].reshape(shape)
        self.v = flat[count:].reshape(shape)

    def release(self, part: np.ndarray) -> None:
        """Give back the pages of `part` (a view of u or v): they are read again from the file when touched."""
        start = part.ctypes.data - self._base
        end = start + part.nbytes
        if not (start >= 0 and end <= self._size):
            return
        page = mmap.PAGESIZE  # whole pages, the neighbours' shared ones too: they keep their data in the file
        low, high = start // page * page, min(-(-end // page) * page, self._size)
        if high > low and hasattr(mmap, "MADV_DONTNEED"):
            self._map.madvise(mmap.MADV_DONTNEED, low, high - low)

    def __reduce__(self):
        """Sent to another process the series travels as its arrays; the mapping stays here."""
        return (_not_shared, ())


def _not_shared() -> None:
    return None
