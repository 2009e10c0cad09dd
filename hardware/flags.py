"""Flag sources: an arm or battery controller on a serial line, and keys in the live view.

:class:`SerialFlags` reads the flag line protocol (:mod:`rowpilot.core.wire.flag_line`):
each line is the whole current set. A controller that is unplugged, or silent
for longer than ``timeout``, is unhealthy: the motors stop (the run command
listens on ``on_health``) because a busy arm or a dead battery could go unseen.
"""

from __future__ import annotations

import logging
import time
from typing import Callable, Iterable

import serial

from rowpilot.core.values import FLAG_KEYS, FLAG_NAMES
from rowpilot.hardware.link import Link
from rowpilot.hardware.ports import PORT_ERRORS, close_quietly, open_port, read_available
from rowpilot.core.wire.flag_line import DEFAULT_BAUD, FlagLineDecoder

log = logging.getLogger("rowpilot.hardware")

FLAG_TIMEOUT_S = 1.0


class SerialFlags:
    """A FlagSource: the last flag set the controller sent."""

    def __init__(self, url: str, baud: int = DEFAULT_BAUD, timeout: float = FLAG_TIMEOUT_S, clock: Callable[[], float] = time.monotonic) -> None:
        self.url = url
        self.baud = baud
        self.timeout = timeout
        self.clock = clock
        self.decoder = FlagLineDecoder(FLAG_NAMES)
        self.current: frozenset[str] = frozenset()
        self.link: Link[serial.SerialBase] = Link(f"flags {url}", self._connect, close_quietly)
        self.link.on_change.append(self._link_changed)
        self.on_health: list[Callable[[bool], None]] = []
        self.healthy = False
        self._last_line = float("-inf")

    def open(self) -> None:
        self.link.open()
        self._last_line = self.clock()  # the first line has ``timeout`` to arrive
        self._set_health(True)

    def read(self) -> frozenset[str]:
        port = self.link.current()
        now = self.clock()
        if port is not None:
            try:
                sets = self.decoder.feed(read_available(port))
            except PORT_ERRORS as exc:
                self.link.lost(exc)
                sets = []
            if sets:
                self.current = sets[-1]
                self._last_line = now
        self._set_health(self.link.up and now - self._last_line <= self.timeout)
        return self.current

    def close(self) -> None:
        self.link.close()

    def _set_health(self, healthy: bool) -> None:
        if healthy != self.healthy:
            self.healthy = healthy
            if not healthy and self.link.up:
                log.error("flags %s: no flag line for %.1f s; motors stopped", self.url, self.timeout)
            for callback in self.on_health:
                callback(healthy)

    def _link_changed(self, up: bool) -> None:
        if up:
            self._last_line = self.clock()
        else:
            self._set_health(False)

    def _connect(self) -> serial.SerialBase:
        return open_port(self.url, self.baud, "flags")


class KeyboardFlags:
    """A FlagSource toggled by keys (``FLAG_KEYS``); the live view feeds it."""

    def __init__(self) -> None:
        self.current: frozenset[str] = frozenset()

    def key(self, ch: str) -> bool:
        """Toggle the flag of key ``ch``; False if the key is not a flag key."""
        flag = FLAG_KEYS.get(ch.lower())
        if flag is None:
            return False
        self.current = self.current ^ {flag}
        return True

    def toggle(self, name: str) -> None:
        """Toggle flag ``name`` (the web view's buttons)."""
        self.current = self.current ^ {name}

    def read(self) -> frozenset[str]:
        return self.current


class UnionFlags:
    """The union of several flag sources, read each tick."""

    def __init__(self, sources: Iterable[object]) -> None:
        self.sources = list(sources)

    def read(self) -> frozenset[str]:
        out: frozenset[str] = frozenset()
        for source in self.sources:
            out |= source.read()  # type: ignore[attr-defined]
        return out
