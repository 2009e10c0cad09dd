"""The LIDAR drivers against emulated sensors on pseudo-terminals (and one over a loopback socket)."""

from __future__ import annotations

import logging
import socket
import threading
import time

import pytest

from rowpilot.hardware.emulators import AsciiLidarDevice, RplidarDevice, SpinningScan
from rowpilot.hardware.lidar import AsciiLidar, RplidarLidar
from rowpilot.hardware.ports import PortError
from rowpilot.core.wire import lidar_decoder
from rowpilot.core.wire import rplidar as rp
from rowpilot.core.wire.lidar_ascii import encode

from tests.support.devices import wall
from tests.support.waiting import wait_until

pytestmark = pytest.mark.wallclock  # threads, ptys, sockets or processes, timed against the wall clock


def collect(source, decoder, seconds: float) -> list[tuple[int, int]]:
    out: list[tuple[int, int]] = []
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        out += decoder.feed(source.read())
        time.sleep(0.01)
    return out


def test_ascii_driver_delivers_the_packets_byte_for_byte(devices):
    device = AsciiLidarDevice(SpinningScan(wall, rate=3600))
    devices(device)
    lidar = AsciiLidar(device.path)
    lidar.open()
    assert lidar.protocol == "ascii"
    decoder = lidar_decoder("ascii")
    got = collect(lidar, decoder, 0.3)
    lidar.close()
    assert len(got) > 360
    assert all(d == wall(a) for a, d in got)
    assert decoder.dropped == 0


def test_ascii_garbage_and_split_frames_are_dropped_and_counted(devices):
    device = AsciiLidarDevice(lambda now: [])
    devices(device)
    lidar = AsciiLidar(device.path)
    lidar.open()
    decoder = lidar_decoder("ascii")
    assert wait_until(lambda: device.pty.host_connected)
    device.inject(encode(10, 1000) + b"\x00\xffA,01x,1000,Z" + encode(11, 1100)[:5])
    assert wait_until(lambda: device.pty.written >= 31)
    time.sleep(0.05)
    first = decoder.feed(lidar.read())
    device.inject(encode(11, 1100)[5:] + b"garbage" + encode(12, 1200))
    time.sleep(0.1)
    second = decoder.feed(lidar.read())
    lidar.close()
    assert first == [(10, 1000)]
    assert second == [(11, 1100), (12, 1200)]  # the split packet is completed across reads
    assert decoder.dropped == 1 and decoder.bytes_dropped == 2 + 12 + 7


def test_ascii_over_a_loopback_socket_url():
    server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    port = server.getsockname()[1]

    def serve() -> None:
        conn, _ = server.accept()
        with conn:  # a bridge streaming turns (pyserial discards what arrived before the port opened)
            try:
                for _ in range(20):
                    conn.sendall(b"".join(encode(a, 1000 + a) for a in range(360)))
                    time.sleep(0.1)
            except OSError:  # the driver closed its end: the test is over
                pass

    threading.Thread(target=serve, daemon=True).start()
    lidar = AsciiLidar(f"socket://127.0.0.1:{port}")
    lidar.open()
    decoder = lidar_decoder("ascii")
    got: list[tuple[int, int]] = []
    assert wait_until(lambda: (got.extend(decoder.feed(lidar.read())), len(got) >= 720)[1], timeout=5)
    lidar.close()
    server.close()
    assert all(d == 1000 + a for a, d in got) and {a for a, _ in got} == set(range(360))
    assert decoder.dropped <= 1  # at most the packet cut by the flush on open


def test_rplidar_handshake_logs_health_and_info_then_streams_samples(devices, caplog):
    caplog.set_level(logging.INFO, logger="rowpilot.hardware")
    device = RplidarDevice(SpinningScan(lambda a: 0 if a == 45 else wall(a), rate=3600))
    devices(device)
    lidar = RplidarLidar(device.path)
    lidar.open()  # a pty cannot set DTR: not an error
    assert lidar.protocol == "rplidar"
    assert device.requests == [rp.STOP, rp.GET_HEALTH, rp.GET_INFO, rp.SCAN]
    assert "health good" in caplog.text and "firmware 1.29" in caplog.text
    decoder = lidar_decoder("rplidar")
    got = collect(lidar, decoder, 0.3)
    lidar.close()
    assert len(got) > 360
    assert {a for a, _ in got} == set(range(360))
    assert all(d == (0 if a == 45 else wall(a)) for a, d in got)  # no returns are kept, as 0
    assert decoder.dropped == 0
    assert wait_until(lambda: device.requests[-1] == rp.STOP)  # STOP on close


def test_rplidar_that_never_answers_is_a_clear_error(devices):
    device = RplidarDevice(lambda now: [], answers=False)
    devices(device)
    lidar = RplidarLidar(device.path, answer_timeout=0.3)
    t0 = time.monotonic()
    with pytest.raises(PortError, match="no answer to GET_HEALTH"):
        lidar.open()
    assert time.monotonic() - t0 < 2.0


def test_rplidar_reporting_a_health_error_is_refused(devices):
    device = RplidarDevice(lambda now: [], health=rp.Health(2, 0x8001))
    devices(device)
    with pytest.raises(PortError, match="health error"):
        RplidarLidar(device.path).open()


def test_rplidar_garbage_mid_stream_resynchronises(devices):
    device = RplidarDevice(SpinningScan(wall, rate=3600))
    devices(device)
    lidar = RplidarLidar(device.path)
    lidar.open()
    decoder = lidar_decoder("rplidar")
    collect(lidar, decoder, 0.1)
    device.inject(b"\x01\x02\x03")
    after = collect(lidar, decoder, 0.3)
    lidar.close()
    assert decoder.bytes_dropped >= 3 and decoder.dropped >= 1
    assert len(after) > 300 and all(d == wall(a) for a, d in after[-300:])


def test_unplugged_sensor_is_noticed_and_reconnected_after_a_full_turn(tmp_path, devices, caplog):
    device = AsciiLidarDevice(SpinningScan(wall, rate=3600), link=tmp_path / "lidar")
    devices(device)
    lidar = AsciiLidar(device.path)
    lidar.link.backoff = (0.05, 0.2)
    health: list[bool] = []
    lidar.on_health.append(health.append)
    lidar.open()
    time.sleep(0.1)
    assert lidar.read()
    device.unplug()
    assert wait_until(lambda: lidar.read() == b"" and not lidar.link.up, timeout=1)
    assert health == [False]
    assert "lost" in caplog.text
    device.plug()
    assert wait_until(lambda: (lidar.read(), health == [False, True])[1], timeout=3)
    assert lidar.healthy
    lidar.close()
