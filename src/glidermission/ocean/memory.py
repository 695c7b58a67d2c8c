"""How much memory a plan needs at its peak and how much there is: a grid is refused for its size only when its
estimated peak exceeds the memory the machine has free (or the budget given with --max-memory)."""

from __future__ import annotations

import os
import re

from ..errors import OptionError

PEAK_BYTES_PER_CELL = 140.0  # above a 32-move plan's peak over its cells: 316 MB on 2000 x 2000 (bench/planners.py)
UNITS = {"": 1, "k": 1e3, "m": 1e6, "g": 1e9, "t": 1e12, "ki": 2**10, "mi": 2**20, "gi": 2**30, "ti": 2**40}


def available_bytes() -> int | None:
    """The memory this machine has free for a new process (Linux's MemAvailable), else its physical memory; None
    when the system does not say."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def parse_memory(text: str, what: str = "--max-memory") -> int:
    """Bytes from 6G, 6GB, 500M, 2.5GiB or a number of bytes."""
    match = re.fullmatch(r"\s*([0-9]*\.?[0-9]+)\s*([kmgt]i?)?b?\s*", str(text).lower())
    if not match or float(match.group(1)) <= 0:
        raise OptionError(f"{what} '{text}' is not an amount of memory; write e.g. 6G, 500M or 2.5GiB")
    return int(float(match.group(1)) * UNITS[match.group(2) or ""])


def human(n: float) -> str:
    """Bytes in words: 2.3 GB, 561 MB."""
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if n >= size:
            return f"{n / size:.1f} {unit}" if n < 100 * size else f"{n / size:,.0f} {unit}"
    return f"{n / 1e3:.0f} kB"


def peak_bytes(cells: int) -> float:
    """The estimated peak of planning `cells` cells. Currents that change in time add little: their snapshots are
    kept in a scratch file (ocean/scratch.py) and read as the search needs them."""
    return cells * PEAK_BYTES_PER_CELL
