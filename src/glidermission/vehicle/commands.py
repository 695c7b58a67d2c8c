"""The commands a ground station gives the simulated glider: start (MISSION_START or the mission mode), hold at
the surface (a pause, or the hold mode), dive on. Every command gets its COMMAND_ACK."""

from __future__ import annotations

import time
from typing import Any

from ..errors import PlanningError
from . import modes
from .flight import Flight

MAX_HOLD_S = 600.0  # wall-clock seconds a station's pause may hold the vehicle at the surface


class Commands:
    """The command handlers of vehicle.glider.SimulatedGlider, which holds the state they act on."""

    def _on_pause(self, msg: Any, peer: tuple[int, int]) -> None:
        """MAV_CMD_DO_PAUSE_CONTINUE at the surface: param1 0 holds there (a station re-planning), 1 dives on.
        Under water there is nothing to hold: TEMPORARILY_REJECTED."""
        ml = self.ml
        now = time.monotonic()
        if int(msg.param1) == 0:
            result = ml.MAV_RESULT_TEMPORARILY_REJECTED
            if self.holding_until is not None:
                self.holding_until = now + MAX_HOLD_S
                result = ml.MAV_RESULT_ACCEPTED
        else:
            if self.holding_until is not None:
                self.holding_until = now
            result = ml.MAV_RESULT_ACCEPTED
        self.conn.mav.command_ack_send(ml.MAV_CMD_DO_PAUSE_CONTINUE, result, 0, 0, *peer)

    def _on_mode(self, command: int, main: int, sub: int, peer: tuple[int, int]) -> None:
        """DO_SET_MODE or SET_MODE (modes.py): mission starts the mission, hold holds at the surface (a pause);
        the vehicle has no other mode."""
        ml = self.ml
        if main == modes.MAIN_AUTO and sub == modes.SUB_MISSION:
            if self.flight is not None and not self.flight.done and self.holding_until is None:
                self.conn.mav.command_ack_send(command, ml.MAV_RESULT_ACCEPTED, 0, 0, *peer)  # flying it already
                return
            if self.holding_until is not None and self.flight is not None and not self.flight.done:
                self.holding_until = time.monotonic()  # dive on
                self.conn.mav.command_ack_send(command, ml.MAV_RESULT_ACCEPTED, 0, 0, *peer)
                return
            self._start(command, peer)
        elif main == modes.MAIN_AUTO and sub == modes.SUB_LOITER:
            holding = self.holding_until is not None
            if holding:
                self.holding_until = time.monotonic() + MAX_HOLD_S
            self.conn.mav.command_ack_send(command, ml.MAV_RESULT_ACCEPTED if holding else
                                           ml.MAV_RESULT_TEMPORARILY_REJECTED, 0, 0, *peer)
        else:
            self.conn.mav.command_ack_send(command, ml.MAV_RESULT_DENIED, 0, 0, *peer)
            self.telemetry.status(f"no such mode (main {main}, sub {sub}): this glider has mission and hold",
                                  self._clock(), severity=4)

    def _on_command(self, msg: Any, peer: tuple[int, int]) -> None:
        ml = self.ml
        if msg.command == ml.MAV_CMD_DO_PAUSE_CONTINUE:
            self._on_pause(msg, peer)
        elif msg.command == ml.MAV_CMD_DO_SET_MODE and int(msg.param1) & ml.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            self._on_mode(msg.command, int(msg.param2), int(msg.param3), peer)
        elif msg.command == ml.MAV_CMD_MISSION_START:
            self._start(msg.command, peer)
        else:
            self.conn.mav.command_ack_send(msg.command, ml.MAV_RESULT_UNSUPPORTED, 0, 0, *peer)

    def _start(self, command: int, peer: tuple[int, int]) -> None:
        """MISSION_START, or the mission mode: fly the mission held from its home."""
        ml = self.ml
        reason = None
        if not self.mission:
            reason = "no mission to start: upload one first"
        elif self.world.crs is None:
            reason = "no crs in the world: cannot place the mission"
        elif reason is None:
            try:
                flight = Flight(self.mission, self.glide, self.flow, self.world.crs, self.mode, self.dt,
                                position=self._idle_fix())
            except PlanningError as exc:
                reason = str(exc)
        if reason is not None:
            self.conn.mav.command_ack_send(command, ml.MAV_RESULT_DENIED, 0, 0, *peer)
            self.telemetry.status(f"refused: {reason}", self._clock(), severity=3, announce=True)
            return
        self.conn.mav.command_ack_send(command, ml.MAV_RESULT_ACCEPTED, 0, 0, *peer)
        self.flight = flight
        self.telemetry.status(f"mission started: {flight.waypoints} glide cycles, {self.mode}", 0.0, announce=True)
        self._next_cycle()
