"""The ground-station side of the mission protocol: upload, download, compare, start, monitor."""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable
from typing import Any

from ..export.mavlink_items import MissionItem
from .items import item_from_message, send_item
from .mavconn import GCS_COMPONENT, GCS_SYSTEM, LinkError, connect, mavutil
from .protocol import FIRST_TIMEOUT, ITEM_TIMEOUT, RETRIES, command_result, mission_result, status_text
from .signing import follow_clock

DOWNLOAD_WINDOW = 16  # requests in flight while reading a mission back


def _udp_port_closed(url: str) -> str | None:
    """For udpout: the system's own answer that no socket is bound at the address (ICMP port unreachable)."""
    import socket

    if not url.startswith("udpout:"):
        return None
    host, port = url[len("udpout:"):].rsplit(":", 1)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.settimeout(0.3)
        try:
            probe.connect((host, int(port)))
            probe.send(b"\0")  # one byte: no MAVLink frame, so a listening vehicle drops it
            probe.recv(1)
        except ConnectionRefusedError:
            return "the port is closed"
        except OSError:
            return None
    return None


REPORTS = ("STATUSTEXT", "MISSION_ITEM_REACHED", "GLOBAL_POSITION_INT", "MISSION_CURRENT")


class GroundStation:
    """One link to one vehicle; every operation retries on silence and fails with a LinkError that says why."""

    def __init__(self, url: str, key: bytes | None = None, system: int = GCS_SYSTEM,
                 component: int = GCS_COMPONENT):
        self.url = url
        self.conn = connect(url, system, component, key)
        self.signing = key is not None
        self.target = (0, 0)
        self.vehicle_signs = False
        self.next_heartbeat = 0.0
        self.deadline: tuple[float, str] | None = None  # (monotonic end, what must be done by then)
        self.pending: deque = deque(maxlen=4096)  # the vehicle's reports that came while we waited for others

    def close(self) -> None:
        self.conn.close()

    def _heartbeat(self) -> None:
        mu = mavutil()
        follow_clock(self.conn.mav)
        self.conn.mav.heartbeat_send(mu.mavlink.MAV_TYPE_GCS, mu.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        self.next_heartbeat = time.monotonic() + 1.0

    def wait_vehicle(self, timeout: float = 10.0) -> None:
        """Speak first (udpout), then wait for the vehicle's heartbeat."""
        mu = mavutil().mavlink
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if time.monotonic() >= self.next_heartbeat:
                self._heartbeat()
            msg = self.conn.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5)
            if msg is None or msg.get_srcSystem() == self.conn.source_system:
                continue
            if msg.type == mu.MAV_TYPE_GCS or msg.autopilot == mu.MAV_AUTOPILOT_INVALID:
                continue  # another ground station, or a companion computer: not a vehicle
            self.target = (msg.get_srcSystem(), msg.get_srcComponent())
            self.vehicle_signs = self.conn.mav.signing.sig_count > 0  # signed frames seen, key or not
            return
        raise LinkError(f"no heartbeat from a vehicle at {self.url} within {timeout:g} s: {self._why_silent()}")

    def _why_silent(self) -> str:
        """What a silent link most likely means, from what can be seen of it."""
        signing = getattr(self.conn.mav, "signing", None)
        rejected = int(getattr(signing, "reject_count", 0) or 0)
        if rejected:
            return (f"{rejected} frames came but none was signed with this key; the vehicle uses another key or "
                    "passphrase, so check --signing-key / --signing-passphrase against the vehicle's")
        closed = _udp_port_closed(self.url)
        if closed:
            return f"nothing listens there ({closed}); start the vehicle or check the address and port"
        if self.url.startswith("tcp:"):
            return ("the connection was taken but nothing came over it: another station may hold the vehicle's link "
                    "(it serves one TCP station at a time)" + ("" if self.signing else ", or the vehicle signs its "
                    "link and answers only a station with its key: give --signing-key or --signing-passphrase"))
        if self.signing:
            return ("something listens there but does not answer; a vehicle that signs answers only a station with "
                    "its own key, so check that --signing-passphrase (or --signing-key) is the vehicle's")
        return ("something listens there but does not answer; if the vehicle signs its link it answers only a "
                "station with its key: give --signing-key or --signing-passphrase")

    def _silence(self, what: str) -> LinkError:
        hint = ""
        if self.vehicle_signs and not self.signing:
            hint = "; its messages are signed, so it needs --signing-key or --signing-passphrase"
        elif self.signing:
            hint = "; check that both ends use the same signing key"
        return LinkError(f"the vehicle did not answer {what} after {RETRIES} retries{hint}")

    def recv(self, types: list[str], timeout: float) -> Any:
        """The next message of these types from our vehicle and for us (a vehicle's replies reach all its peers).
        Its reports (REPORTS) that come meanwhile are kept for whoever asks for them next: an upload in the middle
        of a followed mission loses none of its surfacings."""
        for i, kept in enumerate(self.pending):
            if kept.get_type() in types:
                del self.pending[i]
                return kept
        now = time.monotonic()
        if self.deadline is not None and now > self.deadline[0]:
            raise LinkError(f"{self.deadline[1]}: not done by its deadline; the vehicle keeps answering but never "
                            "finishes (a broken or hostile peer?), or give it longer with --deadline")
        if now >= self.next_heartbeat:  # 1 Hz, as every station: the vehicle forgets silent peers
            self._heartbeat()
        end = now + timeout
        while True:
            msg = self.conn.recv_match(type=list(set(types) | set(REPORTS)), blocking=True,
                                       timeout=max(end - time.monotonic(), 0.0))
            if msg is None:
                return None
            ours = msg.get_srcSystem() == self.target[0] and getattr(msg, "target_system", 0) in (
                0, self.conn.source_system)  # else another system's, or for another station: not silence either
            if ours and msg.get_type() in types:
                return msg
            if ours:
                self.pending.append(msg)
            if time.monotonic() >= end:
                return None

    def upload(self, items: list[MissionItem], progress: Callable[[int, int], None] | None = None,
               kind: int = 0) -> None:
        """MISSION_COUNT, then each item the vehicle asks for, until its MISSION_ACK; of mission type `kind` (0 the
        mission, 1 the fence)."""
        mu = mavutil()
        mav = self.conn.mav
        count = len(items)
        last_sent: Callable[[], None] = lambda: mav.mission_count_send(*self.target, count, kind)  # noqa: E731
        last_sent()
        retries = 0
        timeout = FIRST_TIMEOUT
        highest = -1
        while True:
            msg = self.recv(["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"], timeout)
            if msg is None:
                retries += 1
                if retries > RETRIES:
                    mav.mission_ack_send(*self.target, mu.mavlink.MAV_MISSION_OPERATION_CANCELLED, kind)
                    raise self._silence("the upload" if highest < 0 else f"after item {highest}")
                last_sent()
                continue
            if msg.get_type() == "MISSION_ACK":
                if getattr(msg, "mission_type", 0) != kind:
                    continue
                if msg.type == mu.mavlink.MAV_MISSION_ACCEPTED and highest == count - 1:
                    return
                if msg.type == mu.mavlink.MAV_MISSION_ACCEPTED and count == 0:
                    return
                if msg.type == mu.mavlink.MAV_MISSION_ACCEPTED:
                    continue  # a late acknowledgement of an earlier upload
                busy = msg.type == mu.mavlink.MAV_MISSION_DENIED
                raise LinkError(f"the vehicle refused the mission: {mission_result(msg.type)}"
                                + (" (another upload is under way)" if busy else ""))
            seq = int(msg.seq)
            if getattr(msg, "mission_type", 0) != kind or not 0 <= seq < count:
                continue
            item = items[seq]
            last_sent = lambda item=item: send_item(mav, self.target, item, kind=kind)  # noqa: E731
            last_sent()
            if seq <= highest:
                last_sent()  # asked again: the first copy was lost, so send two this time
            if seq > highest:
                highest = seq
                retries = 0
                if progress is not None:
                    progress(seq + 1, count)
            timeout = ITEM_TIMEOUT

    def download(self, expected: int | None = None, kind: int = 0) -> list[MissionItem]:
        """MISSION_REQUEST_LIST, then every item by MISSION_REQUEST_INT (a window of them in flight, each
        re-asked after 0.25 s of silence, at most 5 times); ends with our MISSION_ACK. A vehicle that claims
        another count than the `expected` one is not read at all."""
        mu = mavutil()
        mav = self.conn.mav
        count = None
        for _ in range(RETRIES + 1):
            mav.mission_request_list_send(*self.target, kind)
            msg = self.recv(["MISSION_COUNT"], FIRST_TIMEOUT)
            if msg is not None and getattr(msg, "mission_type", 0) == kind:
                count = int(msg.count)
                break
        if count is None:
            raise self._silence("MISSION_REQUEST_LIST")
        if expected is not None and count != expected:
            raise LinkError(f"the vehicle holds {count} items, but {expected} were uploaded: it does not hold the "
                            "mission")
        items: dict[int, MissionItem] = {}
        asked: dict[int, tuple[float, int]] = {}  # seq -> (when last asked, retries so far)
        while len(items) < count:
            now = time.monotonic()
            low = min(seq for seq in range(count) if seq not in items)
            for seq in range(low, min(count, low + DOWNLOAD_WINDOW)):
                if seq in items:
                    continue
                when, tries = asked.get(seq, (-math.inf, -1))
                if now - when < ITEM_TIMEOUT:
                    continue
                if tries >= RETRIES:
                    raise self._silence(f"the request for item {seq}")
                for _ in range(1 if tries < 0 else 2):  # after a loss, ask twice: either answer will do
                    mav.mission_request_int_send(*self.target, seq, kind)
                asked[seq] = (now, tries + 1)
            msg = self.recv(["MISSION_ITEM_INT", "MISSION_ITEM"], 0.02)
            if msg is not None and 0 <= int(msg.seq) < count and getattr(msg, "mission_type", 0) == kind:
                items.setdefault(int(msg.seq), item_from_message(msg))
        mav.mission_ack_send(*self.target, mu.mavlink.MAV_MISSION_ACCEPTED, kind)
        return [items[seq] for seq in range(count)]

    def set_current(self, seq: int) -> None:
        """MISSION_SET_CURRENT, until the vehicle reports that item as its current one."""
        for _ in range(RETRIES + 1):
            self.conn.mav.mission_set_current_send(*self.target, seq)
            msg = self.recv(["MISSION_CURRENT"], FIRST_TIMEOUT)
            if msg is not None and int(msg.seq) == seq:
                return
        raise self._silence(f"MISSION_SET_CURRENT {seq}")

    def hold(self, at_surface: bool) -> bool:
        """MAV_CMD_DO_PAUSE_CONTINUE: hold the vehicle at the surface (True) or let it dive on (False); whether the
        vehicle agreed (it cannot hold once it has dived)."""
        mu = mavutil()
        for _ in range(RETRIES + 1):
            self.conn.mav.command_long_send(*self.target, mu.mavlink.MAV_CMD_DO_PAUSE_CONTINUE, 0,
                                            0 if at_surface else 1, 0, 0, 0, 0, 0, 0)
            msg = self.recv(["COMMAND_ACK"], FIRST_TIMEOUT)
            if msg is not None and msg.command == mu.mavlink.MAV_CMD_DO_PAUSE_CONTINUE:
                return msg.result == mu.mavlink.MAV_RESULT_ACCEPTED
        raise self._silence("MAV_CMD_DO_PAUSE_CONTINUE")

    def start(self) -> None:
        """MAV_CMD_MISSION_START; a refusal names the vehicle's reason when it sends one."""
        mu = mavutil()
        for _ in range(RETRIES + 1):
            self.conn.mav.command_long_send(*self.target, mu.mavlink.MAV_CMD_MISSION_START, 0, 0, 0, 0, 0, 0, 0, 0)
            msg = self.recv(["COMMAND_ACK"], FIRST_TIMEOUT)
            if msg is None or msg.command != mu.mavlink.MAV_CMD_MISSION_START:
                continue
            if msg.result == mu.mavlink.MAV_RESULT_ACCEPTED:
                return
            why = self.recv(["STATUSTEXT"], FIRST_TIMEOUT)
            text = "" if why is None else status_text(why)
            raise LinkError(f"the vehicle refused to start the mission: {command_result(msg.result)}"
                            + (f" ({text})" if text else ""))
        raise self._silence("MAV_CMD_MISSION_START")


def verify(sent: list[MissionItem], held: list[MissionItem]) -> None:
    """Item by item: the vehicle must hold exactly the mission (1e-7°, millimetres)."""
    if len(sent) != len(held):
        raise LinkError(f"the vehicle holds {len(held)} items, the mission has {len(sent)}")
    for a, b in zip(sent, held):
        if not a.same_as(b):
            raise LinkError(f"item {a.seq} differs on the vehicle: sent command {a.command} at {a.lat:.7f},"
                            f"{a.lon:.7f} alt {a.alt:.3f}, vehicle holds command {b.command} at {b.lat:.7f},"
                            f"{b.lon:.7f} alt {b.alt:.3f}")
