"""Capture lines: parsing, rowpilot's extra keys, and writing them back."""

from __future__ import annotations

import pytest

from rowpilot.capture import CaptureError, CapturePlayer, CaptureTick, parse_line, read_capture


def test_round_trip_with_extra_keys() -> None:
    tick = CaptureTick(b"A,000,1234,Z\xff", frozenset({"armBusy"}), t=0.5, clock=12.25, faults=frozenset({"/faults/tick_late"}))
    assert parse_line(tick.to_json(), "x:1") == tick


def test_readers_ignore_unknown_keys_and_default_flags() -> None:
    assert parse_line('{"lidar": "", "future": 1}', "x:1") == CaptureTick(b"")


@pytest.mark.parametrize(
    "line,message",
    [('{"lidar": "\\u0100"}', r"above U\+00FF"), ('{"lidar": "", "t": "soon"}', "'t' must be a number"),
     ('{"lidar": "", "faults": ["/direction"]}', "'faults' must be a list of /faults/ keys")],
)
def test_bad_lines(line: str, message: str) -> None:
    with pytest.raises(CaptureError, match=message):
        parse_line(line, "x:1")


def test_player_binds_a_clock_only_when_the_capture_has_one(tmp_path) -> None:
    p = tmp_path / "c.jsonl"
    p.write_text('{"lidar": "", "clock": 3.5}\n\n{"lidar": "", "clock": 3.6}\n')
    player = CapturePlayer(read_capture(p))
    assert "clock" in player.bindings()
    assert [round(player.clock(), 3) for _ in player] == [3.5, 3.6]
    p.write_text('{"lidar": ""}\n')
    assert "clock" not in CapturePlayer(read_capture(p)).bindings()
    with pytest.raises(CaptureError, match="no such capture"):
        read_capture(tmp_path / "missing.jsonl")


def test_an_rplidar_capture_replays_through_the_rplidar_decoder(tmp_path) -> None:
    import io
    import json

    from rowpilot.commands.replay import replay
    from rowpilot.trees import MISSION
    from rowpilot.wire.rplidar import encode_sample

    # RPLIDAR angles run clockwise: 90° clockwise is our 270 (right side).
    samples = b"".join(encode_sample(a, 800, start=(a == 0)) for a in range(0, 360))
    p = tmp_path / "rp.jsonl"
    p.write_text(CaptureTick(samples, protocol="rplidar").to_json() + "\n" + CaptureTick(b"", protocol="rplidar").to_json() + "\n")
    out = io.StringIO()
    runner = replay(p, MISSION, out=out)
    assert runner.get("/lidar/accepted") > 300
    assert json.loads(out.getvalue().splitlines()[-1])["readings"][7] == 800
