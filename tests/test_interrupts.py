"""Ctrl-C, as a terminal sends it (SIGINT to the whole process group, a pipe's reader included), at any moment of
`plan` and through a pipe: one line, exit 130, no traceback, and either nothing written or the whole
plan folder."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

FILES = {"plan.json", "mission.waypoints", "plan.rrd"}


def interrupted_plan(tmp_path, after: float, pipe: bool) -> tuple[int, str, bool]:
    """`plan` on the demo, its stdout a pipe to `cat` if `pipe`, Ctrl-C after `after` s: status, stderr, and
    whether the output folder is whole (False: absent)."""
    out = tmp_path / "o"
    command = [sys.executable, "-m", "glidermission", "plan", "--out", str(out), "--formats", "json,waypoints,rrd"]
    reader = None
    if pipe:  # as a shell runs `glidermission plan | cat`: both in one process group of their own
        reader = subprocess.Popen(["cat"], stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, process_group=0)
        proc = subprocess.Popen(command, stdout=reader.stdin, stderr=subprocess.PIPE, text=True,
                                process_group=reader.pid)
        reader.stdin.close()
    else:
        proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                process_group=0)
    time.sleep(after)
    os.killpg(os.getpgid(proc.pid), signal.SIGINT)  # the terminal's Ctrl-C: everyone in the group
    _, err = proc.communicate(timeout=120)
    if reader is not None:
        reader.wait(timeout=10)
    whole = out.exists() and {p.name for p in out.iterdir()} >= FILES
    assert whole or not out.exists(), sorted(p.name for p in out.iterdir())  # never half a plan folder
    return proc.returncode, err, whole


@pytest.mark.parametrize("pipe", [False, True])
def test_ctrl_c_at_any_moment_of_plan_is_one_line_and_exit_130(tmp_path, pipe):
    statuses = []
    for k, after in enumerate((0.5, 1.0, 1.5, 2.5)):  # importing, planning, writing (Python itself is up)
        code, err, whole = interrupted_plan(tmp_path / str(k), after, pipe)
        statuses.append(code)
        assert "Traceback" not in err and "Exception ignored" not in err, err
        if code == 0:  # it was done before the Ctrl-C came
            assert whole
            continue
        lines = err.strip().splitlines()
        assert code == 130 and len(lines) == 1 and lines[0].startswith("interrupted"), (after, code, err)
        assert ("written in full" in lines[0]) == whole and ("nothing was written" in lines[0]) != whole, lines
    assert statuses.count(130) >= 2, statuses  # most of the moments caught it in flight
