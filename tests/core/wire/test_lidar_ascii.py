"""The ASCII packet assembler: exact examples, and properties over any chunking and any bytes."""

from __future__ import annotations

import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rowpilot.core.wire.lidar_ascii import AsciiDecoder, encode, whole_packets
from tests.plain_paths import PlainAsciiDecoder

WELL_FORMED = re.compile(rb"A,\d{3},\d{4},Z")


def original_machine(stream: bytes) -> list[tuple[int, int]]:
    """The original byte-by-byte assembler (arduino-semantics.md), keeping only well-formed frames."""
    packet = bytearray(12)
    pos = 0
    out = []
    for b in stream:
        if b == ord("A"):
            pos = 0
        packet[pos] = b
        pos += 1
        if b == ord("Z") and pos == 12:
            frame = bytes(packet)
            if WELL_FORMED.fullmatch(frame) and int(frame[2:5]) <= 359:
                out.append((int(frame[2:5]), int(frame[6:10])))
        if pos == 12:
            pos = 0
    return out


def feed_chunks(stream: bytes, cuts: list[int]) -> tuple[list[tuple[int, int]], AsciiDecoder]:
    d = AsciiDecoder()
    out = []
    edges = sorted({c % (len(stream) + 1) for c in cuts} | {0, len(stream)})
    for a, b in zip(edges, edges[1:]):
        out += d.feed(stream[a:b])
    return out, d


packets = st.builds(encode, st.integers(0, 359), st.integers(0, 9999))
junk = st.binary(max_size=20) | st.sampled_from([b"A,12", b"Z", b"A,360,0100,Z", b"A,1x3,0100,Z", b"AAAA", b",Z"])
streams = st.lists(packets | junk, max_size=40).map(b"".join)


def test_examples() -> None:
    d = AsciiDecoder()
    assert d.feed(b"A,000,1234,ZA,001,1240,ZA,00") == [(0, 1234), (1, 1240)]
    assert d.feed(b"2,1251,Z") == [(2, 1251)]
    assert (d.accepted, d.dropped, d.bytes_dropped) == (3, 0, 0)


def test_malformed_frames_are_dropped_and_counted() -> None:
    d = AsciiDecoder()
    assert d.feed(b"A,360,0100,Z" + b"xyz" + b"A,12A,045,0300,Z") == [(45, 300)]
    assert d.accepted == 1
    assert d.dropped == 2  # the out-of-range angle, the truncated "A,12"
    assert d.bytes_dropped == 12 + 3 + 4


def test_encode_rejects_angles_outside_a_turn() -> None:
    with pytest.raises(ValueError):
        encode(360, 100)


@settings(max_examples=300)
@given(streams, st.lists(st.integers(0, 10_000), max_size=12))
def test_any_chunking_decodes_as_the_original(stream: bytes, cuts: list[int]) -> None:
    got, d = feed_chunks(stream, cuts)
    assert got == original_machine(stream)
    assert d.accepted == len(got)


@settings(max_examples=300)
@given(st.binary(max_size=400), st.lists(st.integers(0, 500), max_size=10))
def test_arbitrary_bytes_never_raise_or_leave_the_turn(stream: bytes, cuts: list[int]) -> None:
    got, d = feed_chunks(stream, cuts)
    assert all(0 <= angle <= 359 and 0 <= mm <= 9999 for angle, mm in got)
    assert d.bytes_dropped <= len(stream)


@settings(max_examples=300)
@given(streams, st.lists(st.integers(0, 10_000), max_size=12))
def test_table_lookups_decode_and_count_as_the_plain_decoder(stream: bytes, cuts: list[int]) -> None:
    edges = sorted({c % (len(stream) + 1) for c in cuts} | {0, len(stream)})
    new, old = AsciiDecoder(), PlainAsciiDecoder()
    for a, b in zip(edges, edges[1:]):
        assert new.feed(stream[a:b]) == old.feed(stream[a:b])
        assert (new.accepted, new.dropped, new.bytes_dropped, new._pending) == \
            (old.accepted, old.dropped, old.bytes_dropped, old._pending)


# A stream in step: packets back to back (angles up to 999: those over 359 are dropped), any chunking.
in_step = st.lists(st.builds(lambda a, d: b"A,%03d,%04d,Z" % (a, d), st.integers(0, 999), st.integers(0, 9999)),
                   max_size=30).map(b"".join)
def test_the_byte_walk_decodes_and_counts_as_the_expression() -> None:
    """``whole_packets`` (the compiled build's first try) against the regular expression, chunk by chunk,
    on a clean stream in step and on the same stream with one byte changed."""
    walked: list[bool] = []  # whether the walk took a chunk: both answers must come up, or the test tests little

    @settings(max_examples=300)
    @given(in_step, st.lists(st.integers(0, 400), max_size=12), st.integers(0, 400), st.integers(0, 255))
    def same(stream: bytes, cuts: list[int], at: int, byte: int) -> None:
        for s in (stream, stream[:at] + bytes([byte]) + stream[at + 1:]):
            edges = sorted({c % (len(s) + 1) for c in cuts} | {0, len(s)})
            walk, expr = AsciiDecoder(), AsciiDecoder()
            walk.walk, expr.walk = True, False
            for a, b in zip(edges, edges[1:]):
                walked.append(whole_packets(walk._pending + s[a:b]) is not None and b > a)
                assert walk.feed(s[a:b]) == expr.feed(s[a:b])
                assert (walk.accepted, walk.dropped, walk.bytes_dropped, walk._pending) == \
                    (expr.accepted, expr.dropped, expr.bytes_dropped, expr._pending)

    same()
    assert any(walked) and not all(walked)


def test_the_byte_walk_takes_a_stream_in_step_only() -> None:
    assert whole_packets(b"A,000,1234,ZA,361,0001,ZA,00") == [(0, 1234)]
    assert whole_packets(b"") == []
    assert whole_packets(b"A,000,1234,ZA,0A") is None  # a second A in the unfinished packet
    assert whole_packets(b"A,000,12x4,Z") is None
    assert whole_packets(b"xA,000,1234,Z") is None
