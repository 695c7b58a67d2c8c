"""A soak of the signed simulated glider: mixed garbage, floods and valid uploads from three peers at once.

Peer 1 is the genuine station: signed uploads of 30 items, one after the other, each read back and verified.
Peer 2 floods: random bytes, cut-off frames, one-byte datagrams from ever new ports, and frames signed with a
wrong key carrying the station's ids and a far-future timestamp. Peer 3 is unsigned and speaks the protocol:
MISSION_COUNTs it never follows, CLEAR_ALLs, request lists. Printed: the uploads that completed, those that failed,
the reply time of a signed MISSION_REQUEST_LIST (median and worst) against the same request to a vehicle nobody
attacks (the reference, measured first in this process), and the vehicle's error count (must stay 0).

    python bench/hostile_link.py [--minutes 10]
"""

from __future__ import annotations

import argparse
import hashlib
import random
import socket
import statistics
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))

import linkkit  # noqa: E402

from glidermission.link.client import GroundStation, verify  # noqa: E402
from glidermission.link.mavconn import LinkError  # noqa: E402
from glidermission.ocean.build import load_environment  # noqa: E402
from glidermission.resources import demo_mission  # noqa: E402
from glidermission.usecases.spec import load_mission  # noqa: E402

ML = linkkit.mavutil.mavlink
KEY = hashlib.sha256(b"soak").digest()


def reply_time(gs: GroundStation) -> float:
    """Until the answer to a MISSION_REQUEST_LIST, asked again every 0.25 s as a station does (a flood can make
    the kernel drop a datagram)."""
    began = time.perf_counter()
    while time.perf_counter() - began < 5:
        gs.conn.mav.mission_request_list_send(*gs.target, 0)
        if gs.recv(["MISSION_COUNT"], 0.25) is not None:
            return time.perf_counter() - began
    return float("inf")


def flood(port: int, stop: threading.Event, rng: random.Random, sent: list[int]) -> None:
    wrong = ML.MAVLink(None, srcSystem=255, srcComponent=190)
    wrong.signing.secret_key, wrong.signing.sign_outgoing = b"\x07" * 32, True
    wrong.signing.timestamp = int((time.time() - 1420070400 + 3e8) * 1e5)
    good = wrong.mission_clear_all_encode(1, 1, 0).pack(wrong)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    while not stop.is_set():
        kind = rng.random()
        if kind < 0.3:
            data = bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 280)))
        elif kind < 0.5:
            data = good[: rng.randint(1, len(good) - 1)]
        elif kind < 0.8:
            data = good
        else:
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as once:  # a new sender each time
                once.sendto(b"\x00", ("127.0.0.1", port))
            sent[0] += 1
            continue
        sock.sendto(data, ("127.0.0.1", port))
        sent[0] += 1
        if sent[0] % 100 == 0:
            time.sleep(0.005)
    sock.close()


def unsigned_peer(port: int, stop: threading.Event, sent: list[int]) -> None:
    conn = linkkit.mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=254, source_component=190)
    while not stop.is_set():
        conn.mav.heartbeat_send(6, 8, 0, 0, 0)
        conn.mav.mission_count_send(1, 1, 50, 0)
        conn.mav.mission_clear_all_send(1, 1, 0)
        conn.mav.mission_request_list_send(1, 1, 0)
        sent[0] += 4
        time.sleep(0.05)
    conn.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=float, default=10.0)
    args = parser.parse_args()
    spec = load_mission(demo_mission())
    world = load_environment(spec.environment, spec.vehicle.speed_mps, spec.vehicle.min_water_m)
    items = linkkit.synthetic_items(30)

    port = linkkit.free_port()
    with linkkit.vehicle_thread(world, port, key=KEY, seconds=120):
        gs = GroundStation(f"udpout:127.0.0.1:{port}", KEY)
        gs.wait_vehicle()
        quiet = sorted(reply_time(gs) for _ in range(50))
        gs.close()

    port = linkkit.free_port()
    stop = threading.Event()
    flooded, spoken = [0], [0]
    completed, failed, replies = 0, 0, []
    with linkkit.vehicle_thread(world, port, key=KEY, seconds=args.minutes * 60 + 120) as glider:
        gs = GroundStation(f"udpout:127.0.0.1:{port}", KEY)
        gs.wait_vehicle()
        threads = [threading.Thread(target=flood, args=(port, stop, random.Random(1), flooded), daemon=True),
                   threading.Thread(target=unsigned_peer, args=(port, stop, spoken), daemon=True)]
        for t in threads:
            t.start()
        end = time.monotonic() + args.minutes * 60
        while time.monotonic() < end:
            try:
                gs.upload(items)
                verify(items, gs.download(len(items)))
                completed += 1
            except LinkError as exc:
                failed += 1
                print(f"upload failed: {exc}")
            replies.append(reply_time(gs))
        stop.set()
        for t in threads:
            t.join(timeout=5)
        gs.close()
        errors, peers = glider.errors, len(glider.peers.seen)
    print(f"soak of {args.minutes:g} min: {completed} signed uploads of {len(items)} items completed and verified, "
          f"{failed} failed; {flooded[0]} flood datagrams, {spoken[0]} unsigned protocol messages")
    attacked, calm = statistics.median(replies), statistics.median(quiet)
    print(f"reply time under attack: median {1000 * attacked:.2f} ms, worst {1000 * max(replies):.2f} ms; quiet "
          f"vehicle (reference): median {1000 * calm:.2f} ms, worst {1000 * quiet[-1]:.2f} ms; ratio of medians "
          f"{attacked / calm:.1f}x")
    print(f"vehicle errors {errors}, peers it answers at the end {peers}")


if __name__ == "__main__":
    main()
