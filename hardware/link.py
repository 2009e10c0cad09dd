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

    Stop first, then close: :meth:`lost` runs the ``on_change(False)``
    callbacks (which hold the motors, so the stop is on the motor wire) before
    anything that can block, and hands the failed device to the reconnect
    thread, which says ``farewell(device)`` (a motor driver's last stop on the
    failing port itself, in case it still carries bytes) and only then
    closes it. Closing can take long: pyserial's ``socket://`` close sleeps
    0.3 s, an RPLIDAR's close writes STOP and drains, a tty with unsent bytes
    drains on close; none of it delays a stop or a tick.
    """

    def __init__(
        self,
        name: str,
        connect: Callable[[], T],
        close: Callable[[T], None],
        backoff: tuple[float, float] = BACKOFF,
        farewell: Callable[[T], None] | None = None,
    ) -> None:
        self.name = name
        self._connect = connect
        self._close = close
        self._farewell = farewell
        self.backoff = backoff
        self.device: T | None = None
        self.losses = 0
        self.on_change: list[Callable[[bool], None]] = []
        self._ready: T | None = None
        self._failed: list[T] = []  # lost devices the reconnect thread has yet to close
        self._recovering = False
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
        """The device failed: the callbacks (the stop) first, one log line, then close and reconnect in the background."""
        device, self.device = self.device, None
        if device is None:
            return
        self.losses += 1
        for callback in self.on_change:
            callback(False)
        log.error("%s: lost (%s); motors stopped, reconnecting", self.name, reason(exc))
        with self._lock:
            self._failed.append(device)
            start = not self._recovering and not self._closed.is_set()
            self._recovering = self._recovering or start
        if start:
            self._thread = threading.Thread(target=self._recover, name=f"reconnect {self.name}", daemon=True)
            self._thread.start()
        elif self._closed.is_set():
            self._retire_failed()

    def _retire_failed(self) -> None:
        with self._lock:
            failed, self._failed = self._failed, []
        for device in failed:
            try:
                if self._farewell is not None:
                    self._farewell(device)
            except PORT_ERRORS:
                pass
            try:
                self._close(device)
            except PORT_ERRORS:
                pass

    def _recover(self) -> None:
        self._retire_failed()
        delay = self.backoff[0]
        try:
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
                    self._recovering = False
                return
        finally:
            with self._lock:
                self._recovering = False

    def close(self) -> None:
        """Stop reconnecting and close whatever is connected (a failed device still closing is waited for)."""
        self._closed.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        self._retire_failed()
        with self._lock:
            for device in (self.device, self._ready):
                if device is not None:
                    try:
                        self._close(device)
                    except PORT_ERRORS:
                        pass
            self.device = self._ready = None
