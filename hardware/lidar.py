"""LIDAR drivers: a serial port -> the ByteSource that the LidarIn leaf decodes.

Both drivers hand over the raw wire bytes (``protocol`` tells LidarIn which
decoder to use), so a recorded capture holds exactly what the sensor sent.
A read error means the sensor is gone: the driver reports it to its
:class:`~rowpilot.hardware.link.Link` (one log line, the motors stop, reconnect
with backoff) and returns no bytes. After a reconnection the driver says it is
healthy again only once a fresh full turn of believed samples has arrived: the
same proof (``rowpilot.core.wire.scan_proof``) and the same :class:`FreshTurn` rule
(``rowpilot.core.freshness``, a pure helper of the leaves, imported here
so that the two can never disagree) that LidarIn applies after a stale spell.
"""

from __future__ import annotations

import logging
import time
from typing import Any, Callable

import numpy as np
import serial

from rowpilot.core.freshness import STALE_AFTER, TURN_COVERAGE, FreshTurn
from rowpilot.hardware.link import Link
from rowpilot.hardware.ports import PORT_ERRORS, PortError, close_quietly, open_port, read_available, read_exactly, set_dtr
from rowpilot.core.wire import LidarDecoder, lidar_decoder
from rowpilot.core.wire import rplidar as rp

log = logging.getLogger("rowpilot.hardware")

ASCII_BAUD = 115200
RPLIDAR_BAUD = 115200  # A1 and A2M8; the A2M12 runs at 256000


class SerialLidar:
    """Base of the LIDAR drivers: a Link to the port, and ``read()`` that never raises.

    ``on_health(healthy)`` callbacks hear False when the port fails and True
    when it is back and a full turn of fresh data arrived.
    """

    protocol = "ascii"

    def __init__(self, url: str, baud: int, turn_coverage: float = TURN_COVERAGE, stale_after: float = STALE_AFTER,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.url = url
        self.baud = baud
        self.clock = clock
        self.link: Link[serial.SerialBase] = Link(f"LIDAR {url}", self._connect, self._disconnect)
        self.link.on_change.append(self._link_changed)
        self.on_health: list[Callable[[bool], None]] = []
        self.fresh_turn = FreshTurn(turn_coverage, stale_after)
        self._recovering: LidarDecoder | None = None  # proves the stream after a reconnect
        self._stamps = np.full(360, float("-inf"))
        self.bytes_read = 0

    def open(self) -> None:
        self.link.open()

    def read(self) -> bytes:
        port = self.link.current()
        if port is None:
            return b""
        try:
            data = read_available(port)
        except PORT_ERRORS as exc:
            self.link.lost(exc)
            return b""
        self.bytes_read += len(data)
        if self._recovering is not None and data:
            self._count_fresh(data)
        return data

    def close(self) -> None:
        self.link.close()

    @property
    def healthy(self) -> bool:
        return self.link.up and self._recovering is None

    def _link_changed(self, up: bool) -> None:
        if up:
            self._recovering = lidar_decoder(self.protocol)
            self._stamps = np.full(360, float("-inf"))
            self.fresh_turn.restart(self.clock())
        else:
            self._recovering = None
            for callback in self.on_health:
                callback(False)

    def _count_fresh(self, data: bytes) -> None:
        # A second decode of the same bytes, only until the first fresh turn after a reconnect.
        assert self._recovering is not None
        now = self.clock()
        stamps = self._stamps
        for angle, t in self._recovering.feed_proven(data, now)[1]:
            stamps[angle] = t
        if self.fresh_turn.complete(stamps, now):
            self._recovering = None
            for callback in self.on_health:
                callback(True)

    def _connect(self) -> serial.SerialBase:
        return open_port(self.url, self.baud, f"LIDAR ({self.protocol})")

    def _disconnect(self, port: serial.SerialBase) -> None:
        close_quietly(port)


class AsciiLidar(SerialLidar):
    """The seed's LIDAR bridge: ``A,ddd,dddd,Z`` packets, 115200 8N1, no handshake."""

    protocol = "ascii"

    def __init__(self, url: str, baud: int = ASCII_BAUD, **kwargs: Any) -> None:
        super().__init__(url, baud, **kwargs)


class RplidarLidar(SerialLidar):
    """Slamtec RPLIDAR A1/A2 in standard scan mode.

    Written here rather than taken from PyPI: the ``rplidar`` /
    ``rplidar-roboticia`` packages are unmaintained, drop no-return samples
    (which rowpilot needs: a no return is a reading of max range), open ports
    by device name only (no pyserial URLs) and fail on a pseudo-terminal,
    which cannot set DTR; ``pyrplidar`` and ``adafruit-circuitpython-rplidar``
    have the same gaps.

    Connect: motor on (DTR low on the A1/A2 USB adapter), STOP, wait, flush,
    GET_HEALTH and GET_INFO (logged; a health "error" refuses the sensor),
    SCAN and check its response descriptor. After that, ``read()`` returns
    the raw 5-byte samples for :class:`rowpilot.core.wire.rplidar.ScanDecoder`.
    Close: STOP, motor off.
    """

    protocol = "rplidar"

    def __init__(self, url: str, baud: int = RPLIDAR_BAUD, answer_timeout: float = 1.0, motor_on_dtr: bool = False, **kwargs: Any) -> None:
        super().__init__(url, baud, **kwargs)
        self.answer_timeout = answer_timeout
        self.motor_on_dtr = motor_on_dtr
        self.info: rp.Info | None = None
        self.health: rp.Health | None = None

    def _connect(self) -> serial.SerialBase:
        port = super()._connect()
        try:
            self._handshake(port)
        except BaseException:
            close_quietly(port)
            raise
        return port

    def _handshake(self, port: serial.SerialBase) -> None:
        where = f"RPLIDAR on {self.url}"
        try:
            if not set_dtr(port, self.motor_on_dtr):
                log.debug("%s: the port cannot set DTR (a pseudo-terminal or socket); motor control skipped", where)
            port.write(rp.request(rp.STOP))
            port.flush()
            time.sleep(rp.STOP_SETTLE_S)
            port.reset_input_buffer()
            self.health = rp.Health.parse(self._ask(port, rp.GET_HEALTH, rp.HEALTH_DESCRIPTOR, "GET_HEALTH"))
            self.info = rp.Info.parse(self._ask(port, rp.GET_INFO, rp.INFO_DESCRIPTOR, "GET_INFO"))
        except rp.ProtocolError as exc:
            raise PortError(f"{where}: {exc}") from None
        log.info("%s: %s; health %s", where, self.info, self.health)
        if self.health.status == 2:
            raise PortError(f"{where}: the sensor reports a health error (code {self.health.error_code}); power-cycle it")
        port.write(rp.request(rp.SCAN))
        got = read_exactly(port, rp.DESCRIPTOR_LEN, self.answer_timeout)
        try:
            descriptor = rp.parse_descriptor(got)
        except rp.ProtocolError as exc:
            raise PortError(f"{where}: no answer to SCAN: {exc}") from None
        if descriptor != rp.SCAN_DESCRIPTOR:
            raise PortError(f"{where}: SCAN answered with {descriptor}, expected {rp.SCAN_DESCRIPTOR}")

    def _ask(self, port: serial.SerialBase, cmd: int, expect: rp.Descriptor, what: str) -> bytes:
        port.write(rp.request(cmd))
        head = read_exactly(port, rp.DESCRIPTOR_LEN, self.answer_timeout)
        if not head:
            raise rp.ProtocolError(f"no answer to {what} within {self.answer_timeout:g} s")
        descriptor = rp.parse_descriptor(head)
        if descriptor != expect:
            raise rp.ProtocolError(f"{what} answered with {descriptor}, expected {expect}")
        body = read_exactly(port, expect.length, self.answer_timeout)
        if len(body) != expect.length:
            raise rp.ProtocolError(f"{what} answer cut short ({len(body)} of {expect.length} bytes)")
        return body

    def _disconnect(self, port: serial.SerialBase) -> None:
        try:
            port.write(rp.request(rp.STOP))
            port.flush()
            set_dtr(port, not self.motor_on_dtr)
        except PORT_ERRORS:
            pass
        close_quietly(port)


LIDAR_DRIVERS: dict[str, type[SerialLidar]] = {"ascii": AsciiLidar, "rplidar": RplidarLidar}
