"""The servo-bridge line protocol, host and bridge ends."""

from __future__ import annotations

import pytest

from rowpilot.core.wire import servo_bridge as sb


def test_frames_carry_an_xor_checksum():
    assert sb.encode_command(95, 95) == b"M,095,095*%02X\n" % sb.checksum(b"M,095,095")
    assert sb.STOP == b"S*53\n"
    assert sb.HELLO == b"?*3F\n"
    with pytest.raises(ValueError):
        sb.encode_command(181, 90)


def test_parser_applies_good_lines_in_any_chunking():
    p = sb.BridgeParser()
    data = sb.encode_command(70, 110) + sb.STOP + sb.HELLO
    out = []
    for i in range(len(data)):
        out += p.feed(data[i : i + 1])
    assert out == [sb.Command(70, 110), sb.Command(90, 90, stop=True), sb.Command(-1, -1, hello=True)]
    assert p.errors == []


@pytest.mark.parametrize(
    "line, error",
    [
        (b"M,070,070*00\n", b"E checksum\n"),
        (b"M,070,070\n", b"E no checksum\n"),
        (sb.frame(b"M,200,070"), b"E bad command\n"),
        (sb.frame(b"M,70,070"), b"E bad command\n"),
        (b"X" * 40 + b"\n", b"E too long\n"),
    ],
)
def test_parser_drops_bad_lines_and_says_so(line, error):
    p = sb.BridgeParser()
    assert p.feed(line + sb.encode_command(80, 80)) == [sb.Command(80, 80)]
    assert p.errors == [error]


def test_carriage_returns_are_ignored():
    p = sb.BridgeParser()
    assert p.feed(sb.encode_command(60, 61).replace(b"\n", b"\r\n")) == [sb.Command(60, 61)]
