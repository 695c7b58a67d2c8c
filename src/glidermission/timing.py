"""Times, the one module that parses and writes them: ISO 8601 UTC in every file; a mission's start is
--start-time, else the currents' time, else the Unix epoch."""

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


def parse_time(text: str) -> datetime:
    """An ISO 8601 time as naive UTC, refused with an example when it is not one."""
    try:
        value = datetime.fromisoformat(text.replace("Z", "+00:00"))
    except ValueError:
        raise OptionError(f"--time '{text}' is not an ISO 8601 time; write e.g. 2016-01-26T00:00:00Z") from None
    if value.tzinfo is not None:
        value = value.astimezone(UTC).replace(tzinfo=None)
    return value


def iso_of(date) -> str:
    """A cftime or datetime date as UTC ISO 8601 to the second."""
    return f"{date.year:04d}-{date.month:02d}-{date.day:02d}T{date.hour:02d}:{date.minute:02d}:{date.second:02d}Z"
