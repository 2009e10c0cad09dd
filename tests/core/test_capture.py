"""Capture lines: parsing, rowpilot's extra keys, and writing them back; strict, streamed reading."""

from __future__ import annotations

import json
import subprocess
import sys
import tracemalloc
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rowpilot.core.keys import KEYS
from rowpilot.core.values import FLAG_NAMES
from rowpilot.core.capture import (MAX_DEPTH, CaptureError, CapturePlayer, CaptureReader, CaptureTick, LineFile, _shaped,
                              parse_line, parse_line_strictly, read_capture)
from rowpilot.app.cli import main
from rowpilot.trees import TREES_DIR
from rowpilot.core.yamlfile import Where
from rowpilot.core.wire.lidar_ascii import encode


def test_round_trip_with_extra_keys() -> None:
    tick = CaptureTick(b"A,000,1234,Z\xff", frozenset({"armBusy"}), t=0.5, clock=12.25, faults=frozenset({"/faults/tick_late"}))
    assert parse_line(tick.to_json(), "x") == tick


def test_readers_ignore_unknown_keys_and_default_flags() -> None:
    assert parse_line('{"lidar": "", "future": 1}', "x") == CaptureTick(b"")


@pytest.mark.parametrize(
    "line,message",
    [('{"lidar": "\\u0100"}', r"above U\+00FF"), ('{"lidar": "", "t": "soon"}', "'t' must be a number"),
     ('{"lidar": "", "faults": ["/direction"]}', "'faults' must be a list of /faults/ keys")],
)
def test_bad_lines(line: str, message: str) -> None:
    with pytest.raises(CaptureError, match=message):
        parse_line(line, "x", 1)


def test_player_binds_a_clock_only_when_the_capture_has_one(tmp_path) -> None:
    p = tmp_path / "c.jsonl"
    p.write_text('{"lidar": "", "clock": 3.5}\n\n{"lidar": "", "clock": 3.6}\n')
    player = CapturePlayer(read_capture(p))
    assert "clock" in player.bindings()
    assert [round(player.clock(), 3) for _ in player] == [3.5, 3.6]
    p.write_text('{"lidar": ""}\n')
    assert "clock" not in CapturePlayer(read_capture(p)).bindings()
    with pytest.raises(CaptureError, match=r"missing.jsonl:1:1: no such capture"):
        read_capture(tmp_path / "missing.jsonl")


def test_an_rplidar_capture_replays_through_the_rplidar_decoder(tmp_path) -> None:
    import io
    import json

    from rowpilot.app.commands.replay import replay
    from rowpilot.trees import MISSION
    from rowpilot.core.wire.rplidar import encode_sample

    # RPLIDAR angles run clockwise: 90° clockwise is our 270 (right side).
    samples = b"".join(encode_sample(a, 800, start=(a == 0)) for a in range(0, 360))
    p = tmp_path / "rp.jsonl"
    p.write_text(CaptureTick(samples, protocol="rplidar").to_json() + "\n" + CaptureTick(b"", protocol="rplidar").to_json() + "\n")
    out = io.StringIO()
    runner = replay(p, MISSION, out=out)
    assert runner.get("/lidar/accepted") > 300
    assert json.loads(out.getvalue().splitlines()[-1])["readings"][7] == 800


# --- strict reading: every bad capture is one file:line:col line -------------------------------------

GOOD = '{"t": 0.0, "lidar": "A,000,1234,Z", "flags": [], "clock": 1.0}'

BAD_LINES = [
    # (line 2 of a capture, the message, the column it points at)
    ("[" * 100_000, f"nested deeper than {MAX_DEPTH} levels", MAX_DEPTH + 1),
    ('{"lidar": "", "x": ' + "[" * 50 + "]" * 50 + "}", "nested deeper", 20 + MAX_DEPTH - 1),
    ('{"lidar": "", "t": ' + "9" * 5000 + "}", "an integer of 5000 digits is out of range", 20),
    ('{"lidar": "", "t": -' + "9" * 30 + "}", "an integer of 30 digits", 20),
    ('{"lidar": "", "clock": 1e999}', "the number 1e999 is out of range", 24),
    ('{"lidar": "", "clock": NaN}', "NaN is not a number JSON allows", 24),
    ('{"lidar": "", "t": -Infinity}', "-Infinity is not a number JSON allows", 20),
    ('{"lidar": "", "t": Infinity}', "Infinity is not a number", 20),
    ('{"lidar": "", "lidar": "A"}', "duplicate key 'lidar'", 2),
    ('{"lidar": "", "clock": 0.5}', "'clock' goes backwards: 0.5 after 1.0", 15),
    ('{"lidar": ""}', "'clock' must be on every line or on none", 1),
    ('{"lidar": "", "clock": 2.0, "protocol": "rplidar"}', "'protocol' changed from ascii to rplidar", 29),
    ('{"lidar": "", "clock": 2.0, "protocol": 7}', "'protocol' must be ascii or rplidar, not 7", 29),
    ('{"lidar": 12, "clock": 2.0}', "'lidar' must be a string, not a number", 2),
    ('{"lidar": null, "clock": 2.0}', "'lidar' must be a string, not null", 2),
    ('{"flags": [], "clock": 2.0}', "no 'lidar' key", 1),
    ('{"lidar": "", "clock": "2.0"}', "'clock' must be a number, not a string", 15),
    ('{"lidar": "", "clock": true}', "'clock' must be a number, not a boolean", 15),
    ('{"lidar": "", "clock": 2, "t": [1]}', "'t' must be a number, not a list", 27),
    ('{"lidar": "", "clock": 2, "flags": "armBusy"}', "'flags' must be a list of flag names", 27),
    ('{"lidar": "", "clock": 2, "flags": [1]}', "'flags' must be a list of flag names", 27),
    ('{"lidar": "", "clock": 2, "flags": ["armbusy"]}', "unknown flag 'armbusy'", 27),
    ('{"lidar": "", "clock": 2, "faults": {"/faults/tick_late": true}}', "'faults' must be a list of /faults/ keys", 27),
    ('{"lidar": "", "clock": 2, "faults": [["/faults/tick_late"]]}', "'faults' must be a list of /faults/ keys", 27),
    ('["lidar", ""]', "a capture line is a JSON object, not a list", 1),
    ('"lidar"', "a capture line is a JSON object, not a string", 1),
    ('{"lidar": "', "not JSON: Unterminated string", 11),
    ('{"lidar": "", "clock": 2}}', "not JSON: Extra data", 26),
]


@pytest.mark.parametrize("line,message,col", BAD_LINES)
def test_a_bad_line_is_one_file_line_col_error_and_exit_2(tmp_path, capsys, line, message, col) -> None:
    p = tmp_path / "bad.jsonl"
    p.write_text(GOOD + "\n" + line + "\n" + GOOD.replace("1.0}", "3.0}") + "\n")
    with pytest.raises(CaptureError) as caught:
        read_capture(p)
    assert str(caught.value) == f"{p}:2:{col}: " + str(caught.value).split(": ", 1)[1]
    assert message in str(caught.value) and str(caught.value).startswith(f"{p}:2:{col}: ")
    assert main(["replay", str(p), "--trace", str(tmp_path / "trace.jsonl")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"{p}:2:{col}: ") and "Traceback" not in err
    assert not (tmp_path / "trace.jsonl").exists()  # checked before replaying: no trace file, not even an empty one


def test_a_refused_capture_leaves_an_earlier_trace_alone(tmp_path) -> None:
    p = tmp_path / "bad.jsonl"
    p.write_text(GOOD + "\n" + '"lidar"' + "\n")
    trace = tmp_path / "trace.jsonl"
    trace.write_text("an earlier replay's trace\n")
    assert main(["replay", str(p), "--trace", str(trace)]) == 2
    assert trace.read_text() == "an earlier replay's trace\n"
    good = tmp_path / "good.jsonl"
    good.write_text(GOOD + "\n")
    assert main(["replay", str(good), "--trace", str(trace)]) == 0
    assert len(trace.read_text().splitlines()) == 1  # a good capture replaces it


def test_bytes_that_are_not_utf8_name_their_column(tmp_path) -> None:
    p = tmp_path / "bin.jsonl"
    p.write_bytes(b'{"lidar": "A\xff"}\n')
    with pytest.raises(CaptureError, match=r"bin.jsonl:1:13: not UTF-8 text"):
        read_capture(p)


def test_a_line_too_long_is_refused_without_reading_it_whole(tmp_path, monkeypatch) -> None:
    import rowpilot.core.capture as capture

    monkeypatch.setattr(capture, "MAX_LINE_BYTES", 1000)
    p = tmp_path / "long.jsonl"
    p.write_text('{"lidar": "' + "A" * 5000 + '"}\n')
    with pytest.raises(CaptureError, match=r"long.jsonl:1:1: a line longer than 1000 bytes"):
        read_capture(p)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=300) | st.text(alphabet='{}[]":,0123456789.eE+-truefalsnNIiy\\ ', max_size=300))
def test_any_bytes_give_ticks_or_one_capture_error_never_another_exception(tmp_path_factory, data) -> None:
    p = tmp_path_factory.mktemp("h") / "any.jsonl"
    p.write_bytes(data.encode() if isinstance(data, str) else data)
    try:
        ticks = read_capture(p)
    except CaptureError as exc:
        assert "\n" not in str(exc) and str(exc).startswith(f"{p}:")
    else:
        assert all(isinstance(t, CaptureTick) for t in ticks)


# --- torn last line ---------------------------------------------------------------------------------

def test_a_torn_last_line_replays_the_ticks_before_it_with_one_warning(tmp_path) -> None:
    whole = [CaptureTick(encode(a, 1000), t=a / 100, clock=a / 100).to_json() for a in range(50)]
    p = tmp_path / "torn.jsonl"
    p.write_text("\n".join(whole) + "\n" + whole[0][:17])
    cmd = [sys.executable, "-m", "rowpilot", "replay", str(p), "--tree", str(TREES_DIR / "demo.yaml"), "--trace", "-"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0
    assert len(done.stdout.splitlines()) == 50
    warnings = [x for x in done.stderr.splitlines() if "warning" in x]
    assert warnings == [f"{p}:51: warning: the last line is cut short, as a writer killed mid-line leaves it; "
                        f"replaying the 50 ticks before it"]
    assert "Traceback" not in done.stderr


def test_a_last_line_without_a_newline_that_is_whole_is_a_tick(tmp_path) -> None:
    p = tmp_path / "c.jsonl"
    p.write_text('{"lidar": ""}\n{"lidar": "A"}')
    reader = CaptureReader(p)
    assert len(list(reader)) == 2 and reader.torn is None


def test_a_bad_line_in_the_middle_is_an_error_even_if_it_looks_torn(tmp_path) -> None:
    p = tmp_path / "c.jsonl"
    p.write_text('{"lidar": ""}\n{"lidar": "A\n{"lidar": ""}\n')
    with pytest.raises(CaptureError, match=r"c.jsonl:2:11: not JSON: Unterminated string"):
        read_capture(p)


def test_a_bad_last_line_that_is_whole_json_is_an_error_not_a_tear(tmp_path) -> None:
    p = tmp_path / "c.jsonl"
    p.write_text('{"lidar": ""}\n{"lidar": "", "flags": ["nope"]}')
    with pytest.raises(CaptureError, match="unknown flag 'nope'"):
        read_capture(p)


# --- whole lines, flushed --------------------------------------------------------------------------

def test_line_file_writes_whole_lines_at_least_every_flush_period(tmp_path) -> None:
    now = [0.0]
    p = tmp_path / "out.jsonl"
    f = LineFile(p, flush_every=0.1, clock=lambda: now[0])
    for i in range(10):
        now[0] = i * 0.02
        f.write(json.dumps({"i": i}) + "\n")
        on_disk = p.read_bytes()
        assert on_disk == b"" or on_disk.endswith(b"\n")
        # Nothing older than the flush period is left unwritten.
        assert len(on_disk.splitlines()) >= (i + 1) - int(0.1 / 0.02) - 1
    assert p.read_bytes().count(b"\n") == 6  # flushed at 0.10 s (lines 0-5); lines 6-9 still queued
    f.close()
    assert [json.loads(x)["i"] for x in p.read_text().splitlines()] == list(range(10))


# --- streaming: memory stays flat with the capture's length ----------------------------------------

def write_capture(path: Path, ticks: int) -> None:
    with open(path, "w") as fh:
        for i in range(ticks):
            fh.write(CaptureTick(encode((i * 7) % 360, 450 + i % 50), t=i / 50, clock=i / 50).to_json() + "\n")


def test_reading_a_capture_holds_one_line_at_a_time(tmp_path) -> None:
    p = tmp_path / "long.jsonl"
    write_capture(p, 30_000)
    tracemalloc.start()
    player = CapturePlayer(CaptureReader(p))
    n = sum(1 for _ in player)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert n == 30_000
    assert peak < 200_000, f"peak {peak} bytes: the capture is being held in memory"  # the list took ~10 MB


@pytest.mark.slow
def test_a_180000_tick_capture_replays_in_under_60_mb(tmp_path) -> None:
    """The capture's side of replay (its reading, the LIDAR and flag leaves, the trace) over 180,000 ticks.

    The tree is only the leaves that read the capture, so the test takes seconds, not the minutes
    the whole mission would (the README's figure, 35 MB, is the mission's).
    """
    p = tmp_path / "long.jsonl"
    write_capture(p, 180_000)
    tree = tmp_path / "inputs.yaml"
    tree.write_text("tree:\n  sequence: Inputs\n  children:\n    - leaf: LidarIn\n    - leaf: FlagsIn\n")
    trace = tmp_path / "trace.jsonl"
    code = (
        "import sys\n"
        "from rowpilot.app.cli import main\n"
        f"rc = main(['replay', {str(p)!r}, '--tree', {str(tree)!r}, '--trace', {str(trace)!r}])\n"
        # VmHWM is this process's own peak: ru_maxrss would carry the forking pytest's over execve.
        "print(next(l.split()[1] for l in open('/proc/self/status') if l.startswith('VmHWM:')))\n"
        "sys.exit(rc)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    peak_mb = int(done.stdout.split()[-1]) / 1024  # VmHWM is in kB
    assert sum(1 for _ in open(trace)) == 180_000
    assert peak_mb < 60, f"replay peaked at {peak_mb:.0f} MB"


# --- the writers' shape, read without the JSON decoder ------------------------------------------------

names = st.sampled_from(sorted(FLAG_NAMES) + ["armbusy", "", "a\\u0062", "é"])
fault_names = st.sampled_from(sorted(k for k in KEYS if k.startswith("/faults/")) + ["/faults/nope"])
numbers = st.one_of(st.floats(allow_nan=False, allow_infinity=False), st.integers(-10**20, 10**20),
                    st.sampled_from(["1e999", "-0", "0.5e-3", "1E+2", "01", "1.", ".5", "٣", "NaN", "-Infinity"]))


def number_text(value) -> str:
    return value if isinstance(value, str) else json.dumps(value)


@st.composite
def shaped_lines(draw) -> str:
    """Lines in the shape CaptureTick.to_json writes, with any values, then perhaps one character changed."""
    parts = []
    if draw(st.booleans()):
        parts.append(f'"t": {number_text(draw(numbers))}')
    lidar = draw(st.text(st.characters(max_codepoint=0x110), max_size=20) | st.sampled_from(['\\"', "\\u00cd", "\\x", "\\ud800"]))
    parts.append('"lidar": ' + (json.dumps(lidar) if draw(st.booleans()) else f'"{lidar}"'))
    parts.append('"flags": ' + "[" + ", ".join(f'"{n}"' for n in draw(st.lists(names, max_size=3))) + "]")
    if draw(st.booleans()):
        parts.append(f'"clock": {number_text(draw(numbers))}')
    if draw(st.booleans()):
        parts.append('"faults": [' + ", ".join(f'"{n}"' for n in draw(st.lists(fault_names, max_size=2))) + "]")
    if draw(st.booleans()):
        parts.append(f'"protocol": "{draw(st.sampled_from(["ascii", "rplidar", "ASCII"]))}"')
    line = "{" + ", ".join(parts) + "}"
    if draw(st.booleans()) and line:
        at = draw(st.integers(0, len(line) - 1))
        line = line[:at] + draw(st.sampled_from(['"', "\\", ",", " ", "}", "\x01", "0", "[", "é", ""])) + line[at + 1:]
    return line


def outcome(parse, line: str):
    try:
        return parse(line)
    except CaptureError as exc:
        return str(exc)


@settings(max_examples=600, deadline=None)
@given(shaped_lines())
def test_a_line_of_the_writers_shape_reads_as_the_strict_decoder_reads_it(line: str) -> None:
    assert outcome(parse_line, line) == outcome(parse_line_strictly, line)


def test_the_writers_lines_take_the_shortcut(conformance_dir) -> None:
    lines = [CaptureTick(b"A,001,0100,Z\xcd\x00", frozenset({"armBusy"}), 1.25, 3.0, frozenset({"/faults/tick_late"}),
                         "rplidar").to_json(), CaptureTick(b"").to_json()]
    lines += (conformance_dir / "noise.capture.jsonl").read_text().splitlines()
    for line in lines:
        assert _shaped(line) is not None and _shaped(line) == parse_line_strictly(line)


# --- reading ahead in the replay -----------------------------------------------------------------------


def test_a_player_reading_ahead_gives_the_same_ticks_each_current_when_its_turn_comes(conformance_dir) -> None:
    path = conformance_dir / "mock.capture.jsonl"
    one, ahead = CapturePlayer(CaptureReader(path)), CapturePlayer(CaptureReader(path), read_ahead=64)
    seen = [(tick, one.current.lidar, one.index) for tick in one]
    assert [(tick, ahead.current.lidar, ahead.index) for tick in ahead] == seen
    assert len(seen) == 2376 and seen[100][2] == 100 and seen[100][1] == seen[100][0].lidar


def test_a_bad_line_met_while_reading_ahead_comes_after_the_ticks_before_it() -> None:
    def ticks():
        for i in range(100):
            yield CaptureTick(b"%d" % i)
        raise CaptureError(Where("c.jsonl", 102, 1), "not JSON: Expecting value")

    player = CapturePlayer(ticks(), read_ahead=64)
    got = []
    with pytest.raises(CaptureError, match="c.jsonl:102:1"):
        for tick in player:
            got.append(tick.lidar)
    assert got == [b"%d" % i for i in range(100)]
