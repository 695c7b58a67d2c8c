"""The vehicle's side of the mission protocol: upload, download and clear, one peer uploading at a time.

The mission held is replaced only when a new one is complete (never half a mission); what it misses is
re-asked, what it did not ask for is dropped, a second uploader is DENIED.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..export.mavlink_items import MissionItem
from ..link.items import item_from_message, item_result, send_item
from ..link.mavconn import mavutil
from ..link.protocol import FIRST_TIMEOUT, ITEM_TIMEOUT, MAX_ITEMS, RETRIES, STALL_TIMEOUT


@dataclass
class Upload:
    """A mission upload in progress on the vehicle's side: the items received and the one asked next."""
    peer: tuple[int, int]
    count: int
    items: list[MissionItem] = field(default_factory=list)
    frames: list[int] = field(default_factory=list)  # as each item came: returned so
    asked_at: float = 0.0
    retries: int = 0
    progress_at: float = field(default_factory=time.monotonic)  # when the last new item came


class MissionServer:
    """Answers MISSION_* messages through `mav` (pymavlink's MAVLink object); `on_change` hears of a new or
    cleared mission."""

    def __init__(self, mav: Any, on_change: Callable[[list[MissionItem]], None], kind: int = 0,
                 result: Callable[[MissionItem, Any], int] = item_result):
        self.kind = kind  # the mission type served: 0 the mission, 1 the fence
        self.result = result  # what the vehicle says to each item it is offered
        self.mav = mav
        self.ml = mavutil().mavlink
        self.on_change = on_change
        self.mission: list[MissionItem] = []
        self.frames: list[int] = []  # the frame each item of the mission was sent in: it is read back in it
        self.upload: Upload | None = None
        self.completed: tuple[tuple[int, int], int] | None = None
        self.stalled: dict[tuple[int, int], float] = {}  # peers whose upload stalled: DENIED until then

    def _ack(self, peer: tuple[int, int], result: int) -> None:
        self.mav.mission_ack_send(peer[0], peer[1], result, self.kind)

    def _request(self, copies: int = 1) -> None:
        up = self.upload
        seq = len(up.items)
        for _ in range(copies):
            self.mav.mission_request_int_send(up.peer[0], up.peer[1], seq, self.kind)
        up.asked_at = time.monotonic()

    def _replace(self, items: list[MissionItem], frames: list[int] | None = None) -> None:
        self.mission = items
        self.frames = frames or [item.frame for item in items]
        self.on_change(items)

    def on_count(self, msg: Any, peer: tuple[int, int]) -> None:
        count = int(msg.count)
        if self.stalled.get(peer, 0.0) > time.monotonic():
            self._ack(peer, self.ml.MAV_MISSION_DENIED)
            return
        if self.upload is not None and self.upload.peer != peer:
            self._ack(peer, self.ml.MAV_MISSION_DENIED)
            return
        if self.upload is not None and self.upload.count == count:
            self._request()  # a repeated or late MISSION_COUNT: ask again for what we need
            return
        if count == 0:
            self.upload = None
            self._replace([])
            self._ack(peer, self.ml.MAV_MISSION_ACCEPTED)
            return
        if count > MAX_ITEMS:
            self._ack(peer, self.ml.MAV_MISSION_NO_SPACE)
            return
        self.upload = Upload(peer=peer, count=count)
        self._request()

    def on_item(self, msg: Any, peer: tuple[int, int]) -> None:
        up = self.upload
        seq = int(msg.seq)
        if up is None or up.peer != peer:
            done = self.completed
            if done is not None and done[0] == peer and seq == done[1] - 1:
                self._ack(peer, self.ml.MAV_MISSION_ACCEPTED)  # our final ACK was lost
            return
        if seq != len(up.items):
            self._request()  # out of order or repeated: drop it and ask for the one we need
            return
        item = item_from_message(msg)
        result = self.result(item, self.ml)
        if result != self.ml.MAV_MISSION_ACCEPTED:
            self.upload = None
            self._ack(peer, result)
            return
        up.items.append(item)
        up.frames.append(int(msg.frame))
        up.retries = 0
        up.progress_at = time.monotonic()
        if len(up.items) < up.count:
            self._request()
            return
        self.upload = None
        self.completed = (peer, up.count)
        self._replace(up.items, up.frames)  # the new mission replaces the old one only now, whole
        self._ack(peer, self.ml.MAV_MISSION_ACCEPTED)

    def on_request(self, msg: Any, peer: tuple[int, int], as_int: bool) -> None:
        if self.upload is not None and self.upload.peer == peer:
            return  # a request of its own upload echoed back
        seq = int(msg.seq)
        if not 0 <= seq < len(self.mission):
            return
        item, frame = self.mission[seq], self.frames[seq]
        if as_int:
            send_item(self.mav, peer, item, frame, self.kind)
        else:
            self.mav.mission_item_send(peer[0], peer[1], item.seq, frame, item.command, item.current,
                                       item.autocontinue, *item.params, item.lat, item.lon, item.alt, self.kind)

    def on_request_list(self, peer: tuple[int, int]) -> None:
        self.mav.mission_count_send(peer[0], peer[1], len(self.mission), self.kind)

    def on_clear(self, peer: tuple[int, int]) -> None:
        if self.upload is not None and self.upload.peer != peer:
            self._ack(peer, self.ml.MAV_MISSION_DENIED)
            return
        self._replace([])
        self._ack(peer, self.ml.MAV_MISSION_ACCEPTED)

    def tick(self, now: float) -> None:
        """Re-ask after silence; give an abandoned upload up (the old mission stays), also one whose peer keeps
        talking without ever sending the item asked for (it would hold the slot against every other uploader)."""
        up = self.upload
        if up is None:
            return
        if now - up.progress_at > STALL_TIMEOUT:
            self.upload = None
            self.stalled = {p: t for p, t in self.stalled.items() if t > now}
            self.stalled[up.peer] = now + STALL_TIMEOUT  # let the others have their turn
            self._ack(up.peer, self.ml.MAV_MISSION_OPERATION_CANCELLED)
            return
        if now - up.asked_at <= (FIRST_TIMEOUT if not up.items else ITEM_TIMEOUT):
            return
        up.retries += 1
        if up.retries > RETRIES:
            self.upload = None
            self._ack(up.peer, self.ml.MAV_MISSION_OPERATION_CANCELLED)
        else:
            self._request(copies=2)  # silence means a loss: ask twice, either copy will do
