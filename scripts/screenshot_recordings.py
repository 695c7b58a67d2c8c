"""Screenshots of plan.rrd and sim.rrd as they open in the Rerun viewer, for the README (docs/recordings/).

Plans the bundled demo, flies it with noisy currents, and asks the viewer itself for a picture of each recording
(`rerun FILE --screenshot-to PNG`). The viewer needs a GPU or a software renderer (Mesa's lavapipe for Vulkan,
or llvmpipe for GL) and a display; on a headless machine run it under a virtual one:

    sudo apt install xvfb mesa-vulkan-drivers      # Debian/Ubuntu: a virtual display and software Vulkan
    xvfb-run -a -s "-screen 0 1920x1200x24" python scripts/screenshot_recordings.py

Without a display it tries the viewer's own `--headless` mode first.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "recordings"
SIZE = "1600x1000"


def viewer() -> str:
    return shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))


def shoot(recording: Path, picture: Path) -> None:
    tries = [[]] if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") else [["--headless"], []]
    for extra in tries:
        done = subprocess.run([viewer(), str(recording), *extra, "--screenshot-to", str(picture), "--window-size",
                               SIZE], capture_output=True, text=True, timeout=300)
        if done.returncode == 0 and picture.is_file():
            print(f"wrote {picture}")
            return
    tail = (done.stderr or done.stdout).strip().splitlines()
    sys.exit(f"the Rerun viewer could not draw {recording.name} here ({tail[-1] if tail else done.returncode}); "
             "run this under a display with a GPU or software Vulkan, e.g. xvfb-run (see the top of this script)")


def main() -> None:
    tool = [sys.executable, "-m", "glidermission"]
    with tempfile.TemporaryDirectory() as tmp:
        plan = Path(tmp) / "demo"
        subprocess.run([*tool, "plan", "--out", str(plan)], check=True, capture_output=True)
        subprocess.run([*tool, "simulate", str(plan), "--current-noise", "0.05", "--seed", "2"], capture_output=True)
        OUT.mkdir(parents=True, exist_ok=True)
        for name in ("plan", "sim"):
            shoot(plan / f"{name}.rrd", OUT / f"{name}.png")


if __name__ == "__main__":
    main()
