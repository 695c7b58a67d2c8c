"""Grids built from products, kept for the next run on the same files and box (the planner's everyday loop:
same forecast, another start, goal or speed).

An entry is the grid-map file of the build, named by a digest of everything the build reads: the environment
spec and, for each input file, its path, size and modification time, so an edited or replaced file is read again.
`GLIDERMISSION_CACHE` names the folder (default `$XDG_CACHE_HOME/glidermission`, else `~/.cache/glidermission`);
`GLIDERMISSION_CACHE=off` reads the products every time.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

from .gridmap import GridMap
from .spec import EnvironmentSpec

ENTRIES = 8  # the most recently used grids kept
FORMAT = 2  # bump when a build would give another grid from the same inputs


def cache_folder() -> Path | None:
    """Where built grids are kept (None: the cache is off)."""
    chosen = os.environ.get("GLIDERMISSION_CACHE")
    if chosen is not None:
        return None if chosen.strip().lower() in ("off", "0", "no", "") else Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "glidermission"


def _digest(spec: EnvironmentSpec, files: list[Path]) -> str:
    from .. import __version__

    stamp = []
    for path in files:
        info = path.stat()
        stamp.append((str(path.resolve()), info.st_size, info.st_mtime_ns))
    fields = {k: (str(v) if isinstance(v, Path) else v) for k, v in asdict(spec).items()
              if k not in ("grid", "current_ratio")}  # the ratio is applied after the build
    text = json.dumps({"format": FORMAT, "version": __version__, "spec": fields, "files": stamp}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def cached_build(spec: EnvironmentSpec, files: list[Path], build: Callable[[], GridMap]) -> GridMap:
    """The grid of these inputs from the cache, else built and stored (a cache that cannot be used is skipped)."""
    from .gridfile import read_grid, write_grid

    folder = cache_folder()
    if folder is None:
        return build()
    try:
        entry = folder / f"grid-{_digest(spec, files)}.nc"
    except OSError:
        return build()
    if entry.is_file():
        try:
            grid = read_grid(entry)
            os.utime(entry)
            return grid
        except Exception:  # a damaged entry: built again and replaced
            entry.unlink(missing_ok=True)
    grid = build()
    with contextlib.suppress(Exception):  # a read-only or full cache never fails a plan
        folder.mkdir(parents=True, exist_ok=True)
        write_grid(grid, entry)
        entries = sorted(folder.glob("grid-*.nc"), key=lambda p: p.stat().st_mtime, reverse=True)
        for old in entries[ENTRIES:]:
            old.unlink(missing_ok=True)
    return grid
