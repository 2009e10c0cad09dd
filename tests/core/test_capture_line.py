"""CaptureTick.to_json writes the line replay-format.md gives, as json.dumps writes its dict, byte for byte.

The reference here builds the line's dict from the format (the keys, their
order, ``t`` rounded to the microsecond) and asks ``json.dumps`` for its text:
the writer's own text must be the same for any values, the plain ones a
simulated run writes (its fast path) and the odd ones it leaves to ``json.dumps``.
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import math
from typing import Any

import pytest
from hypothesis import given, settings, strategies as st

from rowpilot.core import keys
from rowpilot.core.capture import CaptureTick, Provenance, parse_line


def reference(tick: CaptureTick, provenance: Provenance | None = None) -> str:
    line: dict[str, Any] = {} if provenance is None else {"rowpilot": provenance.rowpilot, "tree": provenance.tree,
                                                          "tree_sha256": provenance.sha256}
    if tick.t is not None:
        line["t"] = round(tick.t, 6)
    line["lidar"] = tick.lidar.decode("latin-1")
    line["flags"] = sorted(tick.flags)
    if tick.clock is not None:
        line["clock"] = tick.clock
    if tick.faults:
        line["faults"] = sorted(tick.faults)
    if tick.protocol != "ascii":
        line["protocol"] = tick.protocol
    if tick.resolved:
        line["resolved"] = True
    if tick.help is not None:
        line["help"] = tick.help
    return json.dumps(line)


times = st.one_of(st.none(), st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
                  st.floats(0, 10**5).map(lambda t: round(t * 100) / 100))
names = st.frozensets(st.text(max_size=12), max_size=4)
ticks = st.builds(
    CaptureTick, lidar=st.binary(max_size=80), flags=names, t=times, clock=times, faults=names,
    protocol=st.sampled_from(["ascii", "rplidar", "wéird\n\"x\""]), resolved=st.booleans(),
    help=st.one_of(st.none(), st.just({"reason": "blocked", "t": 1.5})))


@settings(max_examples=400, deadline=None)
@given(ticks)
def test_any_tick_is_written_as_json_dumps_writes_its_line(tick: CaptureTick) -> None:
    assert tick.to_json() == reference(tick)


def test_a_simulated_tick_and_the_first_line_of_a_capture() -> None:
    tick = CaptureTick(b"A,101,0443,ZA,102,0468,ZA,1", frozenset({"basketFull", "armBusy"}), t=20.0,
                       clock=20.000000000000327, faults=frozenset({keys.TREE_FAILED}), resolved=True)
    assert tick.to_json() == reference(tick)
    assert json.loads(tick.to_json())["clock"] == 20.000000000000327
    stamp = Provenance("/trees/field_mission.yaml", "0" * 64, "0.1.0")
    assert tick.to_json(stamp) == reference(tick, stamp)
    assert parse_line(tick.to_json(), "x") == tick


def test_values_json_spells_its_own_way_are_left_to_it() -> None:
    # NaN and the infinities (json.dumps' NaN, Infinity), an int time, a numpy-like float subclass.
    class Seconds(float):
        def __repr__(self) -> str:
            return "Seconds()"

    for t in (math.nan, math.inf, -math.inf, 3, Seconds(1.25)):
        tick = CaptureTick(b"A,001,0100,Z", t=t, clock=t)
        assert tick.to_json() == reference(tick)


def test_a_tick_is_made_with_the_fields_it_declares() -> None:
    # CaptureTick writes its own __init__ (a frozen dataclass's costs a field's object.__setattr__ each):
    # its parameters must stay the declared fields, in order, with their defaults.
    params = list(inspect.signature(CaptureTick).parameters.values())
    fields = dataclasses.fields(CaptureTick)
    assert [p.name for p in params] == [f.name for f in fields]
    assert [p.default for p in params[1:]] == [f.default for f in fields[1:]]
    values = (b"A,001,0100,Z", frozenset({"armBusy"}), 1.5, 1.25, frozenset({keys.TREE_FAILED}), "rplidar", True,
              {"reason": "blocked"})
    tick = CaptureTick(*values)
    assert tuple(getattr(tick, f.name) for f in fields) == values
    assert CaptureTick(b"x") == CaptureTick(b"x", frozenset(), None, None, frozenset(), "ascii", False, None)
    assert hash(CaptureTick(b"x", help={"a": 1})) == hash(CaptureTick(b"x"))  # help is left out of the hash
    assert dataclasses.replace(tick, t=2.0) == CaptureTick(*values[:2], 2.0, *values[3:])
    with pytest.raises(dataclasses.FrozenInstanceError):
        tick.t = 3.0  # type: ignore[misc]
