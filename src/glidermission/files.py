"""Atomic file output: a failed run must never leave a half-written file behind."""

from __future__ import annotations

import json
import os
import re
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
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


@contextmanager
def atomic_path(target: Path) -> Iterator[Path]:
    """Yield a temporary path next to `target`; rename it onto `target` only on success."""
    target = Path(target)
    tmp_path = _temporary(target)
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    finally:
        tmp_path.unlink(missing_ok=True)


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


def write_text(target: Path, text: str) -> None:
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")


_NUMBER_LIST = re.compile(r"\[\s*([-+0-9.eE,\s]*?)\s*\]")


def dumps(obj: object) -> str:
    """Indented JSON with lists of numbers kept on one line, so that long paths stay readable."""
    text = json.dumps(obj, indent=1, allow_nan=False)
    return _NUMBER_LIST.sub(lambda m: "[" + ", ".join(p.strip() for p in m.group(1).split(",") if p.strip()) + "]",
                            text)


def write_json(target: Path, obj: object) -> None:
    write_text(target, dumps(obj) + "\n")


def write_with(target: Path, writer: Callable[[Path], None]) -> None:
    """Run `writer(tmp)` and move the result onto `target`."""
    with atomic_path(target) as tmp:
        writer(tmp)
