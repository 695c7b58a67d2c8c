"""Test-side parsing of Slocum mission files, written from the format: the numbered .ma files and their contents."""

from __future__ import annotations

import re
from pathlib import Path


def numbered(out: Path, stem: str) -> list[Path]:
    """A Slocum folder's numbered files of one stem, checked to run on from 10 without a gap."""
    files = sorted(out.glob(f"{stem}[0-9][0-9].ma"), key=lambda p: int(p.stem[len(stem):]))
    assert [int(p.stem[len(stem):]) for p in files] == list(range(10, 10 + len(files)))
    return files


def mafile(path: Path) -> tuple[str, dict[str, float], list[str]]:
    """behavior name, b_args by name (units dropped) and the waypoint lines, comments removed."""
    lines = [line.split("#")[0].strip() for line in path.read_text().splitlines()]
    name = next(line.split("=", 1)[1] for line in lines if line.startswith("behavior_name="))
    args, points, block = {}, [], None
    for line in lines:
        if line.startswith("<start:") or line.startswith("<end:"):
            block = line[7:-1] if line.startswith("<start:") else None
        elif block == "b_arg" and line:
            match = re.fullmatch(r"b_arg:\s*(\w+)\(([^)]*)\)\s+(\S+)", line)
            assert match, line
            args[match[1]] = float(match[3])
        elif block == "waypoints" and line:
            points.append(line)
    return name, args, points
