"""Which addresses a listening vehicle answers."""

from __future__ import annotations

from typing import Any


class Peers:
    """The addresses a listening vehicle answers: those that sent a valid frame (an authenticated one, when signing
    is on; garbage never counts), until they are idle for IDLE_S; at most MAX, and a newcomer evicts the longest
    idle peer that never sent a heartbeat before any that did (a flood of one-frame senders cannot push a station out).

    pymavlink's udpin answers every address that ever sent a byte, forever: strangers would receive the
    vehicle's replies and a flood of one-byte senders would slow every reply.
    """

    IDLE_S = 30.0
    MAX = 16

    def __init__(self) -> None:
        self.seen: dict[tuple[str, int], tuple[float, bool]] = {}  # last heard, has sent a heartbeat

    def heard(self, address: tuple[str, int], messages: list[Any], now: float) -> bool:
        """Whether this datagram's messages come from a peer (admitting a new one)."""
        good = [m for m in messages if m.get_type() != "BAD_DATA" and not m.get_type().startswith("UNKNOWN_")]
        # (pymavlink passes frames of unknown ids on unchecked: neither CRC nor signature verified)
        if not good:
            return address in self.seen
        if address not in self.seen and len(self.seen) >= self.MAX:
            del self.seen[min(self.seen, key=lambda a: (self.seen[a][1], self.seen[a][0]))]
        beat = any(m.get_type() == "HEARTBEAT" for m in good) or self.seen.get(address, (0.0, False))[1]
        self.seen[address] = (now, beat)
        return True

    def active(self, now: float) -> set[tuple[str, int]]:
        for address in [a for a, (t, _) in self.seen.items() if now - t > self.IDLE_S]:
            del self.seen[address]
        return set(self.seen)
