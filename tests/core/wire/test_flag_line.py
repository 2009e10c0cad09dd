"""The flag line protocol."""

from __future__ import annotations

from rowpilot.core.values import FLAG_NAMES
from rowpilot.core.wire import flag_line


def test_encode_sorts_and_checksums():
    assert flag_line.encode([]) == b"F*46\n"
    line = flag_line.encode(["batteryLow", "armBusy"])
    assert line.startswith(b"F armBusy batteryLow*")


def test_decoder_in_any_chunking():
    data = flag_line.encode(["armBusy"]) + flag_line.encode([]) + flag_line.encode(["basketFull", "batteryLow"])
    d = flag_line.FlagLineDecoder(FLAG_NAMES)
    out = []
    for i in range(0, len(data), 3):
        out += d.feed(data[i : i + 3])
    assert out == [frozenset({"armBusy"}), frozenset(), frozenset({"basketFull", "batteryLow"})]
    assert d.accepted == 3 and d.dropped == 0


def test_bad_lines_are_dropped_and_counted_unknown_names_filtered():
    d = flag_line.FlagLineDecoder(FLAG_NAMES)
    good = flag_line.encode(["armBusy", "laserOn"])
    out = d.feed(b"F armBusy*00\n" + b"garbage\n" + b"\xff" * 300 + b"\n" + good)
    assert out == [frozenset({"armBusy"})]
    assert d.dropped == 3 and d.unknown == 1
