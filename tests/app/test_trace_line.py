"""TraceEncoder writes json.dumps(runner.trace()) byte for byte, whatever the blackboard holds."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
import py_trees
import pytest

from rowpilot.core import keys
from rowpilot.core.io import RecordingSink
from rowpilot.core.values import Goals, MotorCommand
from rowpilot.core.capture import CapturePlayer, CaptureReader
from rowpilot.app.runner import Runner
from rowpilot.sim.field import FlagWindow, load_field
from rowpilot.app.sessions.sim import Simulation
from rowpilot.app.trace_line import TraceEncoder
from rowpilot.trees import DEMO, FIELD_MISSION, MISSION


@pytest.mark.parametrize("name,tree", [("noise", MISSION), ("mock", MISSION), ("demo", DEMO)])
def test_every_tick_of_a_conformance_replay(conformance_dir: Path, name: str, tree: Path) -> None:
    player = CapturePlayer(CaptureReader(conformance_dir / f"{name}.capture.jsonl"))
    runner = Runner(tree, {**player.bindings(), "motors": RecordingSink()})
    encode = TraceEncoder()
    for _ in player:
        runner.tick()
        assert encode(runner) == json.dumps(runner.trace())
    assert runner.count > 1000


def test_every_tick_of_a_field_mission_run() -> None:
    # The field mission has no Picking or GoHome state keys: null in the trace.
    field = dataclasses.replace(load_field(), flags=(FlagWindow("basketFull", 8.0, None),))
    sim = Simulation(field, FIELD_MISSION)
    encode = TraceEncoder()
    lines = set()
    for _ in range(1500):
        sim.step()
        line = encode(sim.runner)
        assert line == json.dumps(sim.runner.trace())
        lines.add(json.loads(line)["module"])
    sim.close()
    assert {"Idle", "Picking", "GoHome"} <= lines


ODD: list[tuple[str, Any]] = [
    (keys.MODULE, None), (keys.MODULE, "Pick\u00e9 \"x\"\n"), (keys.MODULE, 3),
    (keys.DIRECTION, True), (keys.DIRECTION, -1.5), (keys.NEXT_TURN, None), (keys.ROWS_PICKED, 2**70),
    (keys.READINGS, (1, 2, True)), (keys.READINGS, [1, 2, 3]), (keys.READINGS, ()),
    (keys.GOALS, None), (keys.GOALS, Goals(0, 1)), (keys.GOALS, Goals(float("nan"), 0.5)), (keys.GOALS, (0.1, 0.2)),
    (keys.MOTORS, MotorCommand(95.0, 95)), (keys.MOTORS, None),
    (keys.MOTORS_RAW, (95.0, float("inf"))), (keys.MOTORS_RAW, (95, 95)), (keys.MOTORS_RAW, None),
    (keys.PICKING_STATE, None), (keys.GO_HOME_STATE, "TURNTOHOME"),
]


def outcome(write: Any) -> tuple[str, Any]:
    try:
        return "text", write()
    except Exception as exc:  # the same error as json.dumps(runner.trace()) counts as the same outcome
        return "error", (type(exc), str(exc))


@pytest.mark.parametrize("key,value", ODD, ids=[f"{k}={v!r}" for k, v in ODD])
def test_values_of_other_types_give_what_json_dumps_gives(conformance_dir: Path, key: str, value: Any) -> None:
    player = CapturePlayer(CaptureReader(conformance_dir / "noise.capture.jsonl"))
    runner = Runner(MISSION, {**player.bindings(), "motors": RecordingSink()})
    encode = TraceEncoder()
    next(iter(player))
    runner.tick()
    assert encode(runner) == json.dumps(runner.trace())
    runner._writer.register_key(key=key, access=py_trees.common.Access.WRITE)
    runner._writer.set(key, value)
    assert outcome(lambda: encode(runner)) == outcome(lambda: json.dumps(runner.trace()))


def test_a_value_json_cannot_write_raises_as_json_dumps_does(conformance_dir: Path) -> None:
    player = CapturePlayer(CaptureReader(conformance_dir / "noise.capture.jsonl"))
    runner = Runner(MISSION, {**player.bindings(), "motors": RecordingSink()})
    next(iter(player))
    runner.tick()
    runner._writer.register_key(key=keys.DIRECTION, access=py_trees.common.Access.WRITE)
    runner._writer.set(keys.DIRECTION, np.int64(1))
    with pytest.raises(TypeError, match="int64 is not JSON serializable"):
        TraceEncoder()(runner)
