"""Stopping the robot on every fault the tree cannot see for itself, and keeping ticks on time.

The tree handles its own faults (``/faults/lidar_stale``, ``/faults/tick_late``:
MotorsOut writes the stop). :class:`SafeSink` adds the ones only the run
command knows about: a port that failed, a flag controller gone quiet. It sits
between MotorsOut and the motor driver; while any *hold* is active every
command from the tree is remembered but not written, and the stop is written
the moment the first hold begins. When the last hold ends, the tree's latest
command is written.

A stall (SIGSTOP, CPU starvation) can also fall inside a tick, between the
LIDAR read and the motor write. The run command gives each tick a
``deadline`` (its start plus the late-tick bound); a command that comes after
it was computed from data as old as the stall, so the stop is written instead,
and :class:`TickSchedule` marks the next tick late, which makes LidarIn void
its data and wait for a fresh turn.
"""

from __future__ import annotations

import logging
import time
from typing import Callable

log = logging.getLogger("rowpilot.hardware")

#: A tick this many periods late sets /faults/tick_late (the motors stop until ticks are on time).
LATE_PERIODS = 5


class SafeSink:
    """A MotorSink wrapper with holds: named reasons that force the stop."""

    def __init__(self, sink: object, clock: Callable[[], float] = time.monotonic) -> None:
        self.sink = sink
        self.clock = clock
        self.holds: set[str] = set()
        self.deadline = float("inf")  # a command after this (clock) time comes from a stalled tick
        self.late_writes = 0
        self._wanted: tuple[int, int] | None = None  # None = the tree asked for the stop

    def overdue(self) -> bool:
        """True once the current tick's deadline has passed: its data is too old to drive on."""
        return self.clock() > self.deadline

    def command(self, left: int, right: int) -> None:
        self._wanted = (left, right)
        if not self.holds:
            self._drive(left, right)

    def _drive(self, left: int, right: int) -> None:
        if self.overdue():
            self.late_writes += 1
            self.sink.stop()  # type: ignore[attr-defined]
        else:
            self.sink.command(left, right)  # type: ignore[attr-defined]

    def stop(self) -> None:
        self._wanted = None
        self.sink.stop()  # type: ignore[attr-defined]

    def hold(self, reason: str) -> None:
        if reason in self.holds:
            return
        first = not self.holds
        self.holds.add(reason)
        if first:
            self.sink.stop()  # type: ignore[attr-defined]

    def release(self, reason: str) -> None:
        if reason not in self.holds:
            return
        self.holds.discard(reason)
        if not self.holds and self._wanted is not None:
            self._drive(*self._wanted)

    def health_callback(self, reason: str) -> Callable[[bool], None]:
        """A callback for a device's ``on_health``/``on_change``: False holds, True releases."""

        def changed(healthy: bool) -> None:
            (self.release if healthy else self.hold)(reason)

        return changed


class TickSchedule:
    """Fixed-rate ticks: wait for the next slot, measure how late a tick started and how long it ran.

    A tick that runs longer than the period is an *overrun* (counted). A tick
    that starts more than ``late_periods`` periods after its slot is *late*:
    :meth:`wait` returns True for it so the caller sets ``/faults/tick_late``;
    so is the tick after one that itself ran longer than that (a stall inside
    a tick). Missed slots are skipped, never run back to back.
    """

    def __init__(self, rate_hz: float, late_periods: int = LATE_PERIODS, clock: Callable[[], float] = time.monotonic, sleep: Callable[[float], None] = time.sleep) -> None:
        if rate_hz <= 0:
            raise ValueError("rate must be positive")
        self.period = 1.0 / rate_hz
        self.late_after = late_periods * self.period
        self.clock = clock
        self.sleep = sleep
        self.next: float | None = None
        self.started = 0.0
        self.overruns = 0
        self.late_ticks = 0
        self.skipped = 0
        self.longest = 0.0
        self.latest_lateness = 0.0
        self._stalled = False  # the last tick ran longer than late_after

    def wait(self) -> bool:
        """Sleep until the next slot; True if this tick starts late enough to stop the motors."""
        now = self.clock()
        if self.next is None:
            self.next = now
        elif now < self.next:
            self.sleep(self.next - now)
            now = self.clock()
        lateness = now - self.next
        self.latest_lateness = lateness
        late = lateness > self.late_after or self._stalled
        self._stalled = False
        if late:
            self.late_ticks += 1
        self.next += self.period
        while self.next <= now:  # slots already past are skipped, not run back to back
            self.next += self.period
            self.skipped += 1
        self.started = now
        return late

    def done(self) -> float:
        """End of the tick: count an overrun; returns the tick's duration."""
        duration = self.clock() - self.started
        self.longest = max(self.longest, duration)
        self._stalled = duration > self.late_after
        if duration > self.period:
            self.overruns += 1
        return duration
