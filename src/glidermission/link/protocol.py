"""The mission protocol's timing and limits, shared by both ends, and readable names of its results."""

from __future__ import annotations

from .mavconn import mavutil

FIRST_TIMEOUT = 1.5  # s of silence before the first request or reply is asked again
ITEM_TIMEOUT = 0.25  # s of silence before an item is asked again
RETRIES = 5  # re-asks before an operation is given up
STALL_TIMEOUT = FIRST_TIMEOUT * (RETRIES + 1)  # s an upload may go without a new item before its slot is freed
MAX_ITEMS = 10_000  # the most items the simulated vehicle stores


def upload_deadline(items: int) -> float:
    """Seconds an upload of this many items and its read-back may take in all, retries included."""
    return 10.0 + 0.5 * items


def _name(enum: str, prefix: str, value: int) -> str:
    entry = mavutil().mavlink.enums[enum].get(int(value))
    return entry.name.removeprefix(prefix) if entry is not None else str(value)


def mission_result(value: int) -> str:
    """MAV_MISSION_RESULT as its name, e.g. DENIED."""
    return _name("MAV_MISSION_RESULT", "MAV_MISSION_", value)


def command_result(value: int) -> str:
    """MAV_RESULT as its name, e.g. DENIED."""
    return _name("MAV_RESULT", "MAV_RESULT_", value)


def status_text(msg) -> str:
    """The words of a STATUSTEXT message, without its padding."""
    text = msg.text if isinstance(msg.text, str) else msg.text.decode(errors="replace")
    return text.rstrip("\x00")


class StatusText:
    """STATUSTEXT as the vehicle meant it: MAVLink 2 sends a text over 50 bytes in chunks of one `id`, the last
    shorter than 50; the whole text comes out when its last chunk is in."""

    def __init__(self) -> None:
        self.parts: dict[int, dict[int, str]] = {}

    def feed(self, msg) -> str | None:
        """The text, once whole (None while chunks are missing)."""
        text = status_text(msg)
        ident = int(getattr(msg, "id", 0) or 0)
        if ident == 0:
            return text
        parts = self.parts.setdefault(ident, {})
        parts[int(getattr(msg, "chunk_seq", 0))] = text
        if len(text.encode()) >= 50:
            while len(self.parts) > 16:  # chunks of texts whose end never came
                del self.parts[next(iter(self.parts))]
            return None
        del self.parts[ident]
        return "".join(parts[k] for k in sorted(parts))
