"""Opening a recording for a person: the Rerun viewer where there is a screen, a command where there is not."""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from ..errors import InputFileError

RECORDINGS = ("sim.rrd", "plan.rrd")


def find_recording(path: Path) -> Path:
    path = Path(path)
    if path.is_dir():
        for name in RECORDINGS:
            if (path / name).is_file():
                return path / name
        raise InputFileError(f"{path}: no plan.rrd or sim.rrd in this folder; run 'glidermission plan' first")
    if not path.is_file():
        raise InputFileError(f"{path}: no such recording")
    if path.suffix != ".rrd":
        raise InputFileError(f"{path}: not a Rerun recording (.rrd); MCAP logs open in Foxglove")
    return path


def has_display() -> bool:
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def viewer_command(recording: Path) -> list[str]:
    exe = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
    return [exe, str(recording.resolve())]


def open_or_explain(path: Path) -> str:
    """Start the viewer in the background when a display exists; otherwise say how to open the file."""
    recording = find_recording(path)
    command = viewer_command(recording)
    if has_display() and Path(command[0]).exists():
        subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
        return f"opened {recording} in the Rerun viewer"
    return (f"no display here; to look at {recording.name} on a machine with a screen, copy it there and run:\n"
            f"  rerun {shlex.quote(str(recording.resolve()))}")
