"""MAVLink mission transfer on loopback: 500 items without loss, 200 through a lossy relay.

Runs the simulated glider in a thread and our ground station against it over real UDP sockets, and
prints the upload times with the time to read the same mission back (the reference, same process).
Target: the 500-item upload without loss in under 2 s.

    python bench/link.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))

import linkkit  # noqa: E402

from glidermission.link.client import GroundStation, verify  # noqa: E402
from glidermission.ocean.build import load_environment  # noqa: E402
from glidermission.resources import demo_mission  # noqa: E402
from glidermission.usecases.spec import load_mission  # noqa: E402


def transfer(world, n: int, lossy: bool) -> tuple[float, float]:
    port = linkkit.free_port()
    items = linkkit.synthetic_items(n)
    with linkkit.vehicle_thread(world, port, seconds=600):
        relay = linkkit.LossyRelay(port) if lossy else None
        gs = GroundStation(f"udpout:127.0.0.1:{relay.listen if relay else port}")
        gs.wait_vehicle()
        began = time.perf_counter()
        gs.upload(items)
        up = time.perf_counter() - began
        began = time.perf_counter()
        held = gs.download()
        down = time.perf_counter() - began
        verify(items, held)
        gs.close()
        if relay:
            relay.close()
    return up, down


def main() -> None:
    spec = load_mission(demo_mission())
    world = load_environment(spec.environment, spec.vehicle.speed_mps, spec.vehicle.min_water_m)
    for n, lossy in ((500, False), (200, True)):
        up, down = transfer(world, n, lossy)
        label = "20% loss each way, 5% duplicates, reordering" if lossy else "no loss"
        print(f"{n} items, {label}: upload {up:.2f} s, read back {down:.2f} s (upload/read-back {up / down:.1f}x)")


if __name__ == "__main__":
    main()
