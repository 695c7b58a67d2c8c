"""Atomic file output: a failed run must never leave a half-written file behind."""

from __future__ import annotations

import json
import os
import re
import tempfile
from collections.abc import Callable
from pathlib import Path


def _temporary(target: Path) -> Path:
    """An empty file next to `target`, with the permissions a plain open() would give."""
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    os.close(fd)
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(tmp, 0o666 & ~mask)
    return Path(tmp)


def write_all(folder: Path, jobs: list[tuple[str, Callable[[Path], None]]]) -> list[Path]:
    """Write every file to a temporary name first; rename them all only when all succeeded."""
    folder = Path(folder)
    existed = folder.exists()
    done: list[tuple[Path, Path]] = []
    try:
        for name, job in jobs:
            tmp = _temporary(folder / name)
            done.append((tmp, folder / name))
            job(tmp)
    except BaseException:
        for tmp, _ in done:
            tmp.unlink(missing_ok=True)
        if not existed and folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()
        raise
    for tmp, target in done:
        os.replace(tmp, target)
    return [target for _, target in done]


_NUMBER_LIST = re.compile(r"\[\s*([-+0-9.eE,\s]*?)\s*\]")


def dumps(obj: object) -> str:
    """Indented JSON with lists of numbers kept on one line, so that long paths stay readable."""
    text = json.dumps(obj, indent=1, allow_nan=False)
    return _NUMBER_LIST.sub(lambda m: "[" + ", ".join(p.strip() for p in m.group(1).split(",") if p.strip()) + "]",
                            text)
