"""An MCAP log with JSON messages under JSON Schemas (Foxglove's well-known ones and our own).

Chunks are small (64 KiB) and go straight to the file, so a writer that dies loses at most the chunk
it was filling; `NonSeekingReader(f).iter_messages(log_time_order=False)` reads the rest.
"""

from __future__ import annotations

import json
from datetime import datetime
from pathlib import Path
from typing import Any

from .. import __version__
from ..resources import schema_text

CHUNK_SIZE = 64 * 1024


def stamp(ns: int) -> dict[str, int]:
    """A foxglove timestamp from nanoseconds."""
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def ns_at(start: datetime, seconds: float) -> int:
    """Integer nanoseconds since the Unix epoch of `start + seconds`."""
    return int(round(start.timestamp() * 1e9)) + int(round(float(seconds) * 1e9))


class McapLog:
    """Register a topic with its schema once, then add messages to it."""

    def __init__(self, path: Path, profile: str = ""):
        from mcap.writer import CompressionType, Writer

        self._file = open(path, "wb")  # noqa: SIM115 - closed in finish()
        self._writer = Writer(self._file, chunk_size=CHUNK_SIZE, compression=CompressionType.ZSTD)
        self._writer.start(profile=profile, library=f"glidermission {__version__}")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._sequence = 0

    def topic(self, topic: str, schema_name: str, metadata: dict[str, str] | None = None) -> None:
        if schema_name not in self._schemas:
            data = schema_text(f"mcap/{schema_name}.json").encode()
            self._schemas[schema_name] = self._writer.register_schema(schema_name, "jsonschema", data)
        self._channels[topic] = self._writer.register_channel(topic, "json", self._schemas[schema_name],
                                                              metadata or {})

    def write(self, topic: str, log_ns: int, message: dict[str, Any]) -> None:
        self._sequence += 1
        self._writer.add_message(self._channels[topic], log_time=log_ns, publish_time=log_ns,
                                 data=json.dumps(message, allow_nan=False, separators=(",", ":")).encode(),
                                 sequence=self._sequence)
        self._file.flush()  # a finished chunk reaches the file at once; the open one is all a crash loses

    def metadata(self, name: str, values: dict[str, str]) -> None:
        self._writer.add_metadata(name, values)

    def finish(self) -> None:
        self._writer.finish()
        self._file.flush()
        self._file.close()
