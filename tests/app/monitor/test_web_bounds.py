"""``--web``'s bounds (issue 18): what any client can take of the monitor process, and that it never reaches the tick.

The page is served by the monitor process started by :class:`Monitors`, as in
a run; small limits keep the tests quick. Raw sockets play the clients a
browser would never be: half-open, short-bodied, too many.
"""

from __future__ import annotations

import argparse
import json
import socket
import time

import pytest

from rowpilot.app.monitor.attach import TOKEN_ENV, Monitors
from rowpilot.app.monitor.web import WebLimits, token_matches
from rowpilot.app.runner import Runner
from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags
from rowpilot.trees import MISSION

from tests.support.ports import free_port

pytestmark = pytest.mark.wallclock

LIMITS = WebLimits(max_connections=6, max_event_streams=2, header_timeout=1.0, body_timeout=1.0, write_timeout=2.0)


@pytest.fixture
def served(monkeypatch):
    monkeypatch.setenv(TOKEN_ENV, "field-token")
    runner = Runner(MISSION, {"lidar": BufferSource(), "flags": StaticFlags(), "motors": RecordingSink()})
    flags: list[str] = []
    port = free_port()
    monitors = Monitors(argparse.Namespace(web=str(port), groot=None), runner, on_flag=flags.append,
                        publish_every=0, web_limits=LIMITS)
    runner.tick()
    yield port, runner, monitors, flags
    monitors.close()


def connect(port: int) -> socket.socket:
    s = socket.create_connection(("127.0.0.1", port), timeout=5)
    return s


def response(s: socket.socket, timeout: float = 5.0) -> bytes:
    s.settimeout(timeout)
    data = b""
    try:
        while True:
            chunk = s.recv(65536)
            if not chunk:
                break
            data += chunk
            if b"\r\n\r\n" in data and (b"Content-Length: " not in data or data.endswith(b"}")):
                head, _, body = data.partition(b"\r\n\r\n")
                length = [int(line.split(b":")[1]) for line in head.split(b"\r\n") if line.lower().startswith(b"content-length:")]
                if length and len(body) >= length[0]:
                    break
    except (socket.timeout, ConnectionResetError):
        pass
    return data


def status_of(data: bytes) -> int:
    return int(data.split(b" ", 2)[1]) if data.startswith(b"HTTP/1.1 ") else 0


def post(port: int, body: bytes, length: int | None = None) -> tuple[int, bytes, float]:
    s = connect(port)
    start = time.monotonic()
    s.sendall(b"POST /control HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: %d\r\n\r\n"
              % (len(body) if length is None else length) + body)
    data = response(s)
    s.close()
    return status_of(data), data, time.monotonic() - start


def apply(runner: Runner, monitors: Monitors) -> None:
    deadline = time.monotonic() + 3
    while time.monotonic() < deadline:
        runner.tick()  # the tick applies what came (after_tick)
        if monitors.apply_controls() == 0:
            time.sleep(0.02)
        else:
            return


def test_connections_beyond_the_bound_get_503_at_once_and_half_open_ones_are_timed_out(served) -> None:
    port, *_ = served
    half_open = [connect(port) for _ in range(LIMITS.max_connections)]
    for s in half_open:
        s.sendall(b"GET / HTTP/1.1\r\nHost: x\r\n")  # the request is never finished
    time.sleep(0.3)
    extra = connect(port)
    start = time.monotonic()
    data = response(extra, timeout=3)
    assert status_of(data) == 503 and time.monotonic() - start < 1.0, data
    # The half-open ones are closed when the header time is up: the server answers again.
    time.sleep(LIMITS.header_timeout + 0.5)
    for s in half_open:
        s.settimeout(1)
        assert s.recv(100) == b""  # closed by the server
        s.close()
    s = connect(port)
    s.sendall(b"GET /tree HTTP/1.1\r\nHost: x\r\n\r\n")
    assert status_of(response(s)) == 200
    s.close()


def test_a_body_shorter_than_its_length_is_a_400_when_the_time_is_up(served) -> None:
    port, runner, monitors, flags = served
    code, data, took = post(port, b'{"token": "field-token", ', length=200)
    assert code == 400 and b"did not arrive" in data
    assert LIMITS.body_timeout - 0.2 < took < LIMITS.body_timeout + 2.0
    code, data, _ = post(port, b"x" * (LIMITS.max_body_bytes + 1))
    assert code in (400, 413)
    apply(runner, monitors)
    assert flags == []


TOKENS = ["field-tokén", "\ud800", "x" * 3000, 12, None, ["field-token"], "", "field-token ", "\x00field-token"]


def test_any_token_is_compared_safely_and_refused(served) -> None:
    port, runner, monitors, flags = served
    for token in TOKENS:
        body = json.dumps({"token": token, "flag": "armBusy"}).encode()
        code, data, _ = post(port, body)
        assert code == 403, (token, data)
        assert not token_matches(token, "field-token")
    assert not token_matches("x" * 1_000_000, "field-token") and token_matches("field-token", "field-token")
    code, _, _ = post(port, json.dumps({"token": "field-token", "flag": "armBusy"}).encode())
    assert code == 200  # the server lived through them all and takes the right token
    apply(runner, monitors)
    assert flags == ["armBusy"]


def test_event_streams_beyond_the_bound_get_503(served) -> None:
    port, *_ = served
    streams = []
    for _ in range(LIMITS.max_event_streams):
        s = connect(port)
        s.sendall(b"GET /events HTTP/1.1\r\nHost: x\r\n\r\n")
        s.settimeout(3)
        assert s.recv(4096).startswith(b"HTTP/1.1 200")
        streams.append(s)
    s = connect(port)
    s.sendall(b"GET /events HTTP/1.1\r\nHost: x\r\n\r\n")
    assert status_of(response(s)) == 503
    for s in streams:
        s.close()


def test_a_control_goes_to_the_tick_through_the_bounded_queue(served) -> None:
    port, runner, monitors, flags = served
    for flag in ("armBusy", "basketFull"):
        assert post(port, json.dumps({"token": "field-token", "flag": flag}).encode())[0] == 200
    assert post(port, json.dumps({"token": "field-token", "stop": True}).encode())[0] == 409  # no on_stop here
    assert post(port, json.dumps({"token": "field-token", "flag": "noSuchFlag"}).encode())[0] == 400
    deadline = time.monotonic() + 3
    while len(flags) < 2 and time.monotonic() < deadline:
        runner.tick()
        time.sleep(0.02)
    assert flags == ["armBusy", "basketFull"]
