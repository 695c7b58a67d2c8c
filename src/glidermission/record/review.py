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
STARTUP_S = 3.0  # a viewer still running after this has opened its window


def find_recording(path: Path) -> Path:
    """The recording a review opens: the file named, or the one a plan folder holds."""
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


def _reachable(path: str | None = None, address: tuple[str, int] | None = None) -> bool:
    import socket

    family = socket.AF_UNIX if path else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        probe.settimeout(1.0)
        try:
            probe.connect(path or address)
        except OSError:
            return False
    return True


def has_display() -> bool:
    """A display server that answers, not only a variable naming one (a stale DISPLAY would open nothing)."""
    if sys.platform in ("darwin", "win32"):
        return True
    wayland = os.environ.get("WAYLAND_DISPLAY")
    if wayland:
        socket_path = wayland if wayland.startswith("/") else os.path.join(os.environ.get("XDG_RUNTIME_DIR", ""),
                                                                           wayland)
        if _reachable(path=socket_path):
            return True
    display = os.environ.get("DISPLAY", "")
    host, _, rest = display.rpartition(":")
    number = rest.split(".")[0]
    if not number.isdigit():
        return False
    if host in ("", "unix"):
        return _reachable(path=f"/tmp/.X11-unix/X{number}")
    return _reachable(address=(host, 6000 + int(number)))


def viewer_command(recording: Path) -> list[str]:
    """The command that opens a recording in its viewer, so it can be shown or run."""
    exe = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
    return [exe, str(recording.resolve())]


def open_or_explain(path: Path) -> str:
    """Start the viewer in the background when a display exists; otherwise say how to open the file."""
    recording = find_recording(path)
    command = viewer_command(recording)
    elsewhere = (f"to look at {recording.name} on a machine with a screen, copy it there and run:\n"
                 f"  rerun {shlex.quote(str(recording.resolve()))}")
    if not has_display():
        return f"no display here (no display server answers); {elsewhere}"
    if not Path(command[0]).exists():
        return f"the Rerun viewer is not installed here (pip install rerun-sdk); {elsewhere}"
    viewer = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        code = viewer.wait(timeout=STARTUP_S)
    except subprocess.TimeoutExpired:
        return f"opened {recording} in the Rerun viewer"
    return f"the Rerun viewer stopped at once (exit status {code}) on this display; {elsewhere}"
