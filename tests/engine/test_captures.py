"""The engine against stock py_trees on real inputs: the conformance captures and simulator captures.

Each capture is replayed twice through the same tree file, once per engine;
after every tick every node's status and ``feedback_message`` and the trace
line must be the same. A second pass wraps every node's ``initialise`` and
``terminate`` with a recorder (which also takes the engine off its
nothing-to-call paths) and compares the calls, in order, tick by tick.
``--render`` output, which shows the statuses, must be identical too.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
from pathlib import Path
from typing import Any

import pytest

from rowpilot.core.io import RecordingSink
from rowpilot.core.capture import CapturePlayer, read_capture
from rowpilot.app.commands.replay import replay
from rowpilot.app.runner import Runner
from rowpilot.sim.field import FlagWindow, load_field
from rowpilot.app.sessions.sim import Simulation
from rowpilot.trees import DEMO, FIELD_MISSION, MISSION, TREES_DIR

HEADLAND = TREES_DIR / "mission_headland.yaml"
CONFORMANCE = [("mock", MISSION), ("noise", MISSION), ("demo", DEMO)]


def instrument(runner: Runner, log: list[tuple[str, str, Any]]) -> None:
    for i, node in enumerate(runner.root.iterate()):
        label = f"{i}:{node.name}"

        def initialise(inner=node.initialise, label=label) -> None:
            log.append((label, "initialise", None))
            inner()

        def terminate(new_status, inner=node.terminate, label=label) -> None:
            log.append((label, "terminate", new_status))
            inner(new_status)

        node.initialise, node.terminate = initialise, terminate
    if runner.engine is not None:
        runner.engine.recompile()  # methods replaced on the instances: compile again


def run(capture: Path, tree: Path, engine: str, lifecycle: bool, upto: int | None = None) -> list[Any]:
    """Per tick, a digest of every node's status and message, the trace line and (``lifecycle``) the calls.

    Digests keep a long capture's comparison small in memory; with ``upto`` the run stops there and
    returns that tick's full record instead, to show what differs.
    """
    player = CapturePlayer(read_capture(capture))
    runner = Runner(tree, {**player.bindings(), "motors": RecordingSink()}, engine=engine)
    log: list[tuple[str, str, Any]] = []
    if lifecycle:
        instrument(runner, log)
    nodes = list(runner.root.iterate())
    ticks = []
    for t, tick in enumerate(player):
        for key in tick.faults:
            runner.set_fault(key, True)
        log.clear()
        runner.tick()
        for key in tick.faults:
            runner.set_fault(key, False)
        record = ([(n.name, n.status, n.feedback_message) for n in nodes], runner.trace(), list(log))
        if t == upto:
            return [record]
        ticks.append(hashlib.blake2b(repr(record).encode(), digest_size=16).digest())
    return ticks


def assert_same(capture: Path, tree: Path) -> int:
    for lifecycle in (False, True):
        stock = run(capture, tree, "py_trees", lifecycle)
        fast = run(capture, tree, "rowpilot", lifecycle)
        assert len(fast) == len(stock) > 0
        for t, (a, b) in enumerate(zip(fast, stock)):
            if a != b:
                got, want = run(capture, tree, "rowpilot", lifecycle, t), run(capture, tree, "py_trees", lifecycle, t)
                assert got == want, f"{capture.name} ({tree.name}), tick {t}, lifecycle={lifecycle}"
    return len(stock)


@pytest.mark.parametrize("name,tree", CONFORMANCE, ids=[c[0] for c in CONFORMANCE])
def test_conformance_captures_tick_like_py_trees(conformance_dir: Path, name: str, tree: Path) -> None:
    assert assert_same(conformance_dir / f"{name}.capture.jsonl", tree) > 100


def record(tmp_path: Path, tree: Path, seconds: float, flags: tuple[FlagWindow, ...]) -> Path:
    field = dataclasses.replace(load_field(), flags=flags)
    path = tmp_path / f"{tree.stem}.capture.jsonl"
    with path.open("w", encoding="utf-8") as out:
        sim = Simulation(field, tree, record=out)
        sim.run(seconds)
        sim.close()
    return path


# Flags chosen so each mission passes through Idle, GoHome and its own states.
SIM_CASES = [
    # mission.yaml's 40 s against stock py_trees: over a minute under load, the slow set (the conformance
    # captures hold the mission to stock py_trees in the fast set).
    pytest.param(MISSION, 40.0, (FlagWindow("armBusy", 3.0, 4.0), FlagWindow("basketFull", 20.0, None)),
                 marks=pytest.mark.slow),
    (DEMO, 20.0, (FlagWindow("armBusy", 5.0, 6.0),)),
    pytest.param(HEADLAND, 75.0, (FlagWindow("armBusy", 3.0, 3.5),), marks=pytest.mark.slow),
    # Into the first headland turn (its RUNNING leaf under running_is_success), with an Idle spell.
    pytest.param(FIELD_MISSION, 65.0, (FlagWindow("armBusy", 3.0, 3.5),), marks=pytest.mark.slow),
]


@pytest.mark.parametrize("tree,seconds,flags", SIM_CASES, ids=["mission", "demo", "mission_headland", "field_mission"])
def test_simulator_captures_of_every_shipped_mission_tick_like_py_trees(
        tmp_path: Path, tree: Path, seconds: float, flags: tuple[FlagWindow, ...]) -> None:
    capture = record(tmp_path, tree, seconds, flags)
    assert assert_same(capture, tree) == int(seconds * 100)


def test_every_shipped_mission_is_covered() -> None:
    missions = {p for p in TREES_DIR.glob("*.yaml") if "MotorsOut" in p.read_text() and "LidarIn" in p.read_text()}
    assert missions == {MISSION, DEMO, HEADLAND, FIELD_MISSION}


def test_render_is_the_same_on_both_engines(conformance_dir: Path) -> None:
    outs = []
    for engine in ("py_trees", "rowpilot"):
        out = io.StringIO()
        replay(conformance_dir / "mock.capture.jsonl", MISSION, render=True, render_out=out, engine=engine)
        outs.append(out.getvalue())
    assert outs[0] == outs[1]
    assert outs[0].count("── tick") > 100 and "✓" in outs[0] and "✕" in outs[0]
