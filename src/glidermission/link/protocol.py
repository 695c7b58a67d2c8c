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
