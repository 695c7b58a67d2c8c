"""MAVLink 2 signing made safe against forgery and replay: the check in the right order, timestamps kept at the
wall clock, and the state kept across restarts."""

from __future__ import annotations

import hashlib
import hmac
import json
import os
import time
from pathlib import Path
from typing import Any

from ..errors import InputFileError


def check_signature(mav: Any, msgbuf: bytearray, system: int, component: int) -> bool:
    """pymavlink's check, in the safe order: a stream's timestamp moves only for a frame whose signature verifies.

    pymavlink stores the timestamp first, so one forged frame with a far-future timestamp and the station's ids
    would make every genuine frame after it look old.
    """
    signing = mav.signing
    digest = hashlib.sha256(signing.secret_key + bytes(msgbuf[:-6])).digest()[:6]
    if not hmac.compare_digest(digest, bytes(msgbuf[-6:])):
        return False
    low, high = mav.mav_sign_unpacker.unpack(msgbuf[-12:-6])
    timestamp = low + (high << 32)
    stream = (msgbuf[-13], system, component)
    last = signing.stream_timestamps.get(stream)
    if last is not None and timestamp <= last:
        return False  # a replay
    floor = getattr(mav, "signing_floor", None)
    if last is None and floor is not None and timestamp < floor:
        return False  # older than our start, and we kept no record of its stream: perhaps a replay
    if last is None and timestamp + 6_000_000 < signing.timestamp:
        return False  # a new stream more than a minute behind our clock
    signing.stream_timestamps[stream] = timestamp
    signing.timestamp = max(signing.timestamp, timestamp)
    return True


SIGNING_EPOCH = 1420070400  # 2015-01-01 UTC: signing timestamps count 10 µs from it


def follow_clock(mav: Any) -> None:
    """Keep our signing timestamp at least the wall clock, as MAVLink asks: pymavlink only adds one per frame, so
    a long-running end would fall behind and look like a replay to a peer that restarted since."""
    signing = getattr(mav, "signing", None)
    if signing is not None and signing.secret_key is not None:
        signing.timestamp = max(signing.timestamp, int((time.time() - SIGNING_EPOCH) * 1e5))


class SigningState:
    """The signing timestamps kept across restarts in a small JSON file, so that a frame captured before a restart
    is not taken again; without a file the wall clock at start is the floor of every new stream."""

    def __init__(self, mav: Any, path: Path | None):
        self.mav, self.path, self.saved_at, self.written = mav, path, 0.0, ""
        signing = mav.signing
        if path is None or not path.is_file():
            mav.signing_floor = signing.timestamp
            return
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
            signing.timestamp = max(signing.timestamp, int(doc["timestamp"]))
            for link, system, component, stamp in doc["streams"]:
                signing.stream_timestamps[(int(link), int(system), int(component))] = int(stamp)
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise InputFileError(f"{path}: not a readable signing state ({exc}); delete it to start afresh (frames "
                            "captured in the last minute could then be replayed)") from None

    def save(self, now: float, every: float = 1.0) -> None:
        if self.path is None or now - self.saved_at < every:
            return
        signing = self.mav.signing
        doc = {"timestamp": signing.timestamp,
               "streams": [[*k, v] for k, v in sorted(signing.stream_timestamps.items())]}
        self.saved_at = now
        text = json.dumps(doc)
        if text == self.written:
            return
        tmp = self.path.with_name(self.path.name + ".tmp")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, self.path)
        self.written = text
