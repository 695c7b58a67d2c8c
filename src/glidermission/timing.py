"""Absolute mission times: the start is --start-time, else the currents' time, else the Unix epoch."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta

from .errors import OptionError

EPOCH = "1970-01-01T00:00:00Z"


def mission_start(start_time: str | None, grid_time: str | None) -> datetime:
    """A mission's start as naive UTC: the time given, else the currents', else 1970-01-01."""
    text = start_time or grid_time or EPOCH
    try:
        value = datetime.fromisoformat(text.replace("Z", "+00:00"))
    except ValueError:
        raise OptionError(f"--start-time '{text}' is not an ISO 8601 time; write e.g. 2016-01-26T00:00:00Z") from None
    return value.replace(tzinfo=UTC) if value.tzinfo is None else value.astimezone(UTC)


def iso(start: datetime, seconds: float = 0.0) -> str:
    """UTC ISO 8601 of a start plus seconds, as every file writes times."""
    return (start + timedelta(seconds=float(seconds))).strftime("%Y-%m-%dT%H:%M:%S.%fZ")[:-4] + "Z"
