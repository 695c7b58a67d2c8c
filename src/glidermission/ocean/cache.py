"""Grids built from products, kept for the next run on the same files and box (the planner's everyday loop:
same forecast, another start, goal or speed).

An entry is the grid-map file of the build, named by a digest of everything the build reads: the environment
spec and, for each input file, its path, size and modification time, so an edited or replaced file is read again.
`GLIDERMISSION_CACHE` names the folder (default `$XDG_CACHE_HOME/glidermission`, else `~/.cache/glidermission`);
`GLIDERMISSION_CACHE=off` reads the products every time.

Each entry is sealed: `grid-<digest>.nc.seal` beside it holds a mark and the SHA-256 of the entry's content. An
entry whose content does not match its seal (damaged, or replaced) is built again; a file without our seal (one
of the user's, in a folder they pointed the cache at) is never read as an entry, nor deleted.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

from ..errors import InputFileError
from ..files import read_text, write_file
from .gridmap import GridMap
from .origin import FileOrigin, file_stamp
from .spec import EnvironmentSpec

ENTRIES = 8  # the most recently used grids kept
FORMAT = 3  # bump when a build would give another grid from the same inputs (3: entries are sealed)
MARK = "glidermission grid cache"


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
              if k not in ("grid", "current_ratio", "max_memory")}  # the ratio is applied after the build
    text = json.dumps({"format": FORMAT, "version": __version__, "spec": fields, "files": stamp}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _content_digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _seal(entry: Path) -> Path:
    return entry.with_name(entry.name + ".seal")


def _sealed_digest(entry: Path) -> str | None:
    """The content digest our seal gives for this entry; None when it has no seal of ours."""
    try:
        seal = json.loads(read_text(_seal(entry), 4096, "cache seal"))
        return seal["sha256"] if seal.get("mark") == MARK else None
    except (OSError, ValueError, TypeError, KeyError, AttributeError, InputFileError):
        return None


def _remove(entry: Path) -> None:
    """An entry of ours and its seal (a file without our seal stays)."""
    if _sealed_digest(entry) is not None:
        entry.unlink(missing_ok=True)
        _seal(entry).unlink(missing_ok=True)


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
    sealed = _sealed_digest(entry)
    if sealed is not None and entry.is_file():
        try:
            if _content_digest(entry) == sealed:
                os.utime(entry)  # used last now; before reading, so that the grid is known to be this file
                return read_grid(entry)
        except Exception:  # a damaged entry: built again and replaced
            pass
        _remove(entry)
    grid = build()
    if entry.exists() or _seal(entry).exists():
        return grid  # a file of someone else's has our entry's name: left alone, the grid not kept
    with contextlib.suppress(Exception):  # a read-only or full cache never fails a plan
        folder.mkdir(parents=True, exist_ok=True)
        write_grid(grid, entry)
        stamp = file_stamp(entry)
        seal = json.dumps({"mark": MARK, "sha256": _content_digest(entry)})
        write_file(_seal(entry), lambda tmp: tmp.write_text(seal, encoding="utf-8"))
        ours = [p for p in folder.glob("grid-*.nc") if _sealed_digest(p) is not None]
        for old in sorted(ours, key=lambda p: p.stat().st_mtime, reverse=True)[ENTRIES:]:
            _remove(old)
        return grid.known_as(FileOrigin.of(entry, stamp, grid))  # the entry is this grid: a plan folder copies it
    return grid
