"""Atomic file output: a failed run must never leave a half-written file behind."""

from __future__ import annotations

import json
import os
import re
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_path(target: Path) -> Iterator[Path]:
    """Yield a temporary path next to `target`; rename it onto `target` only on success."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    finally:
        tmp_path.unlink(missing_ok=True)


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
