"""app/monitor/channel.py: the tick's channels never wait, drop the oldest snapshot, and bound every message."""

from __future__ import annotations

import socket
import threading

import pytest

from rowpilot.app.monitor.channel import (
    DatagramReceiver, DatagramSender, FrameError, FrameReader, FrameWriter, LatestReceiver, LatestSender, datagram_pair,
    read_frame_blocking, stream_pair, write_frame_blocking,
)


def test_a_full_snapshot_queue_loses_its_oldest_message_and_the_sender_never_waits() -> None:
    a, b = datagram_pair(buffer=64 << 10)
    sender, receiver = LatestSender(a, b.dup(), max_bytes=16 << 10), LatestReceiver(b, max_bytes=16 << 10)
    for i in range(200):  # far more than the buffer holds, and nobody reads: every send returns at once
        assert sender.send(i.to_bytes(4, "big") + b"x" * 8000)
    assert sender.dropped > 100 and sender.sent == 200
    newest = receiver.latest()
    assert newest is not None and int.from_bytes(newest[:4], "big") == 199  # the newest survives
    assert receiver.latest() is None  # and everything before it was read or dropped
    assert not sender.send(b"x" * (16 << 10 + 1)) and sender.too_big == 1


def test_the_snapshot_sender_goes_on_when_the_monitor_is_gone() -> None:
    a, b = datagram_pair()
    sender = LatestSender(a, b.dup())
    b.close()  # the monitor process died: its end closed, the tick's second handle keeps the channel open
    for _ in range(100):
        assert sender.send(b"y" * 10000)


def test_controls_are_refused_when_the_queue_is_full_and_taken_a_few_at_a_time() -> None:
    a, b = datagram_pair(buffer=8192)
    sender, receiver = DatagramSender(b), DatagramReceiver(a)
    sent = 0
    while sender.send(b'["flag", "armBusy"]') and sent < 10_000:
        sent += 1
    assert 0 < sent < 10_000  # bounded: the queue filled and the next one was refused, at once
    assert len(receiver.take(8)) == 8
    assert sender.send(b'["stop", true]')  # room again
    assert not sender.send(b"z" * 5000)  # over MAX_CONTROL_BYTES


def test_frames_arrive_whole_in_any_number_of_reads_and_a_frame_over_the_bound_is_an_error() -> None:
    ours, theirs = stream_pair()
    reader = FrameReader(ours, max_frame=1 << 20)
    theirs.setblocking(True)
    payloads = [b"a" * 10, b"b" * 300_000, b""]
    writer = threading.Thread(target=lambda: [write_frame_blocking(theirs, p) for p in payloads])
    writer.start()
    got: list[bytes] = []
    while len(got) < 3:
        got += reader.read(4096)  # a small slice per call, as a tick takes it
    writer.join()
    assert got == payloads
    theirs.sendall(((1 << 20) + 1).to_bytes(4, "big") + b"c" * 100)  # a length over the bound: refused at once
    with pytest.raises(FrameError, match="at most"):
        for _ in range(100):
            reader.read(1 << 16)
    theirs.close()


def test_the_frame_writer_queues_without_waiting_and_refuses_beyond_its_bound() -> None:
    ours, theirs = stream_pair()
    writer = FrameWriter(ours, max_pending=1 << 20)
    for _ in range(10):
        assert writer.send(b"x" * 60_000)  # nobody reads: what the socket does not take waits, bounded
    assert not writer.send(b"y" * (1 << 20)) and writer.refused == 1
    theirs.setblocking(True)
    writer.flush()
    assert read_frame_blocking(theirs) == b"x" * 60_000
    ours.close()
    theirs.close()


def test_a_datagram_pair_is_unix_and_non_blocking() -> None:
    a, b = datagram_pair()
    assert a.family == socket.AF_UNIX and a.type == socket.SOCK_DGRAM
    with pytest.raises(BlockingIOError):
        b.recv(10)
