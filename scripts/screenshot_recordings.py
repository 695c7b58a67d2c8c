"""Screenshots of plan.rrd and sim.rrd as they open in the Rerun viewer, for the README (docs/recordings/).

Plans the bundled demo, flies it with noisy currents, and asks the viewer itself for a picture of each recording
(`rerun FILE --screenshot-to PNG`). The viewer needs a display and a GPU or a software renderer. On a headless
machine install a virtual display and Mesa's software Vulkan, and this script starts the display itself:

    sudo apt install xvfb mesa-vulkan-drivers      # Debian/Ubuntu
    python scripts/screenshot_recordings.py

With a display already there (DISPLAY set) it uses that one.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "recordings"
WINDOW = (1600, 1000)  # logical pixels; the viewer draws its pictures at twice that


def viewer() -> str:
    return shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))


@contextlib.contextmanager
def display() -> Iterator[dict[str, str]]:
    """The environment the viewer runs in: the caller's display, or an Xvfb of our own. Xvfb puts the pointer
    at the middle of its screen, so the screen is made wider and taller than twice the drawn window: a pointer
    over a view would draw its hover card into the picture."""
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        yield dict(os.environ)
        return
    if not shutil.which("Xvfb"):
        sys.exit("no display and no Xvfb: install a virtual display and software Vulkan "
                 "(Debian/Ubuntu: sudo apt install xvfb mesa-vulkan-drivers), or run this where there is a screen")
    w, h = (int(2.2 * 2 * n) for n in WINDOW)
    read, write = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", f"{w}x{h}x24", "-nolisten", "tcp"],
                              pass_fds=(write,), stderr=subprocess.DEVNULL)
    os.close(write)
    try:
        with os.fdopen(read) as f:
            number = f.readline().strip()
        if not number:
            sys.exit("Xvfb did not start")
        yield {**os.environ, "DISPLAY": f":{number}"}
    finally:
        server.terminate()
        server.wait(timeout=10)


def shoot(recording: Path, picture: Path, env: dict[str, str]) -> None:
    done = subprocess.run([viewer(), str(recording), "--screenshot-to", str(picture),
                           "--window-size", "x".join(map(str, WINDOW))], capture_output=True, text=True, timeout=300,
                          env=env)
    if done.returncode != 0 or not picture.is_file():
        tail = (done.stderr or done.stdout).strip().splitlines()
        sys.exit(f"the Rerun viewer could not draw {recording.name} here ({tail[-1] if tail else done.returncode}); "
                 "it needs a GPU or software Vulkan (Debian/Ubuntu: sudo apt install mesa-vulkan-drivers)")
    from PIL import Image  # a palette keeps the README's pictures small; the viewer's dark theme has few colours
    # (the octree keeps a thin plot line's colour, where median cut gives its few pixels to a big grey bucket)
    Image.open(picture).convert("RGB").quantize(colors=256, method=Image.Quantize.FASTOCTREE).save(picture,
                                                                                                  optimize=True)
    print(f"wrote {picture.relative_to(ROOT)}")


def main() -> None:
    tool = [sys.executable, "-m", "glidermission"]
    with tempfile.TemporaryDirectory() as tmp:
        plan = Path(tmp) / "demo"
        subprocess.run([*tool, "plan", "--out", str(plan)], check=True, capture_output=True)
        subprocess.run([*tool, "simulate", str(plan), "--current-noise", "0.05", "--seed", "2"], capture_output=True)
        OUT.mkdir(parents=True, exist_ok=True)
        with display() as env:
            for name in ("plan", "sim"):
                shoot(plan / f"{name}.rrd", OUT / f"{name}.png", env)


if __name__ == "__main__":
    main()
