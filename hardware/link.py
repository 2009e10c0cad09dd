"""A serial device that may be unplugged: connect, notice the loss, reconnect with backoff.

The first connection happens in the caller's thread, so a wrong port or a
device that never answers is reported at start-up. After a loss, reconnecting
(which for an RPLIDAR or a servo bridge means a handshake of up to a few
seconds) runs in a background thread so the control loop keeps ticking and
keeps the motors stopped meanwhile. Each loss and each recovery logs one line.
"""

from __future__ import annotations

import logging
import threading
from typing import Callable, Generic, TypeVar

from rowpilot.hardware.ports import PORT_ERRORS, PortError, reason

log = logging.getLogger("rowpilot.hardware")

T = TypeVar("T")

#: First and longest wait between reconnection attempts, seconds.
BACKOFF = (0.1, 2.0)


class Link(Generic[T]):
    """Holds the connected device ``T`` that ``connect()`` returns, or None while it is away.

    ``on_change(up)`` is called in the control thread: with False when
    :meth:`lost` is called, with True when :meth:`current` adopts a new
    connection.
    """

    def __init__(
        self,
        name: str,
        connect: Callable[[], T],
        close: Callable[[T], None],
        backoff: tuple[float, float] = BACKOFF,
    ) -> None:
        self.name = name
        self._connect = connect
        self._close = close
        self.backoff = backoff
        self.device: T | None = None
        self.losses = 0
        self.on_change: list[Callable[[bool], None]] = []
        self._ready: T | None = None
        self._lock = threading.Lock()
        self._closed = threading.Event()
        self._thread: threading.Thread | None = None

    def open(self) -> T:
        """Connect now, in this thread; PortError if the device is missing or does not answer."""
        self.device = self._connect()
        return self.device

    @property
    def up(self) -> bool:
        return self.device is not None

    def current(self) -> T | None:
        """The connected device, adopting one the reconnect thread has just made."""
        if self.device is None and self._ready is not None:
            with self._lock:
                self.device, self._ready = self._ready, None
            log.warning("%s: reconnected", self.name)
            for callback in self.on_change:
                callback(True)
        return self.device

    def lost(self, exc: BaseException) -> None:
        """The device failed: close it, log one line, start reconnecting."""
        device, self.device = self.device, None
        if device is None:
            return
        self.losses += 1
        log.error("%s: lost (%s); motors stopped, reconnecting", self.name, reason(exc))
        try:
            self._close(device)
        except PORT_ERRORS:
            pass
        for callback in self.on_change:
            callback(False)
        if not self._closed.is_set() and (self._thread is None or not self._thread.is_alive()):
            self._thread = threading.Thread(target=self._reconnect, name=f"reconnect {self.name}", daemon=True)
            self._thread.start()

    def _reconnect(self) -> None:
        delay = self.backoff[0]
        while not self._closed.wait(delay):
            try:
                device = self._connect()
            except (PortError, *PORT_ERRORS) as exc:
                log.debug("%s: reconnect failed: %s", self.name, exc)
                delay = min(delay * 2, self.backoff[1])
                continue
            with self._lock:
                if self._closed.is_set():
                    self._close(device)
                else:
                    self._ready = device
            return

    def close(self) -> None:
        """Stop reconnecting and close whatever is connected."""
        self._closed.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        with self._lock:
            for device in (self.device, self._ready):
                if device is not None:
                    try:
                        self._close(device)
                    except PORT_ERRORS:
                        pass
            self.device = self._ready = None
