"""Tick cost of mission.yaml, against the same nodes built by hand, and replay throughput.

    python benchmarks/tick.py [--ticks N]

Prints figures for the README; it asserts nothing. Each tick decodes one
64-byte LIDAR chunk (five packets and a split one) and maps goals to motors.
"""

from __future__ import annotations

import argparse
from importlib.metadata import version
import io
import operator
import os
import platform
import statistics
import time
from pathlib import Path

import py_trees
from py_trees.common import ComparisonExpression

from rowpilot.behaviours import keys
from rowpilot.behaviours.counters import Increment
from rowpilot.behaviours.direction import FlipNextTurn, SetDirection
from rowpilot.behaviours.flags import AnyFlag, FlagsIn
from rowpilot.behaviours.goals import GoalHandler, SetGoals
from rowpilot.behaviours.io import BufferSource, RecordingSink, StaticFlags
from rowpilot.behaviours.lidar import LidarIn
from rowpilot.behaviours.motors import MotorsOut
from rowpilot.behaviours.readings import InRow, ReadingInRange
from rowpilot.runner import Runner
from rowpilot.trees import MISSION
from rowpilot.wire.lidar_ascii import encode

Seq, Sel = py_trees.composites.Sequence, py_trees.composites.Selector


def chunks(n: int) -> list[bytes]:
    """n chunks of 64 bytes of a steady row scan (side-fronts ~1200 mm: in a row)."""
    stream = b"".join(encode(a % 360, 1200 if a % 360 in range(20, 340) else 2500) for a in range(n * 6))
    return [stream[i * 64:(i + 1) * 64] for i in range(n)]


def wired(leaf, remap=None):
    leaf.wire(remap)
    return leaf


def put(name: str, key: str, value):
    return py_trees.behaviours.SetBlackboardVariable(name=name, variable_name=key, variable_value=value, overwrite=True)


def check(name: str, key: str, value, op=operator.eq):
    return py_trees.behaviours.CheckBlackboardVariableValue(name=name, check=ComparisonExpression(key, value, op))


def hand_built() -> py_trees.behaviour.Behaviour:
    """mission.yaml's nodes, written directly in py_trees (no loader)."""
    idle = Seq("Idle", memory=False, children=[
        wired(AnyFlag(flags=["armBusy", "batteryDead", "obstacleWhileTurning"], faults=[keys.LIDAR_STALE, keys.TICK_LATE, keys.LINK_DOWN])),
        put("m", keys.MODULE, "Idle"), wired(SetGoals())])
    inrow = Seq("INROW", memory=False, children=[check("s", keys.GO_HOME_STATE, "INROW"), Sel("x", memory=False, children=[
        Seq("f", memory=False, children=[wired(InRow()), Sel("c", memory=False, children=[check("d", keys.DIRECTION, 0), wired(FlipNextTurn())]),
                                         wired(SetDirection(to="straight"))]),
        Seq("h", memory=False, children=[py_trees.behaviours.CompareBlackboardVariables("n", keys.NEXT_TURN, keys.INITIAL_TURN, operator.ne),
                                         wired(SetDirection(to="initial_turn")), put("t", keys.GO_HOME_STATE, "TURNTOHOME")]),
        wired(SetDirection(to="next_turn"))])])
    turn_home = Seq("TURNTOHOME", memory=False, children=[check("s", keys.GO_HOME_STATE, "TURNTOHOME"), Sel("h", memory=False, children=[
        py_trees.decorators.Inverter("n", wired(ReadingInRange(feeler="sideFrontOfDirection", above=1000, below=2500))),
        put("o", keys.GO_HOME_STATE, "OUTOFROW")])])
    out_of_row = Seq("OUTOFROW", memory=False, children=[
        wired(Increment(), {"counter": keys.GO_HOME_COUNTER}),
        Sel("h", memory=False, children=[Seq("t", memory=False, children=[check("c", keys.GO_HOME_COUNTER, 900, operator.gt),
                                                                          wired(SetDirection(to="next_turn"))]),
                                         wired(SetDirection(to="straight"))]),
        Sel("w", memory=False, children=[check("c", keys.GO_HOME_COUNTER, 1000, operator.lt), put("z", keys.GO_HOME_COUNTER, 0)])])
    go_home = Seq("GoHome", memory=False, children=[wired(AnyFlag(flags=["basketFull", "batteryLow", "goHomeRequest"])),
                                                    put("m", keys.MODULE, "GoHome"),
                                                    Sel("state", memory=False, children=[inrow, turn_home, out_of_row])])
    straight = Seq("STRAIGHT", memory=False, children=[check("s", keys.PICKING_STATE, "STRAIGHT"), wired(SetDirection(to="straight")),
                                                       Sel("e", memory=False, children=[wired(InRow()), put("t", keys.PICKING_STATE, "TURNING")])])
    turning = Seq("TURNING", memory=False, children=[wired(SetDirection(to="next_turn")), Sel("b", memory=False, children=[
        py_trees.decorators.Inverter("n", wired(InRow())),
        Seq("r", memory=False, children=[wired(FlipNextTurn()), wired(Increment()), put("s", keys.PICKING_STATE, "STRAIGHT")])])])
    picking = Seq("Picking", memory=False, children=[put("m", keys.MODULE, "Picking"),
                                                     Sel("state", memory=False, children=[straight, turning])])
    decide = Seq("Decide", memory=False, children=[
        wired(LidarIn()), wired(FlagsIn()), wired(GoalHandler()), Sel("Module", memory=False, children=[idle, go_home, picking])])
    return Seq("Mission", memory=False, children=[
        Sel("Decide or stop", memory=False, children=[decide, put("f", keys.TREE_FAILED, True)]), wired(MotorsOut())])


INITIAL = {keys.DIRECTION: 0, keys.NEXT_TURN: 1, keys.INITIAL_TURN: 1, keys.ROWS_PICKED: 0,
           keys.PICKING_STATE: "STRAIGHT", keys.GO_HOME_STATE: "INROW", keys.GO_HOME_COUNTER: 0}


def time_ticks(tick, src: BufferSource, data: list[bytes]) -> list[float]:
    out = []
    clock = time.perf_counter_ns
    for chunk in data:
        src.push(chunk)
        t0 = clock()
        tick()
        out.append((clock() - t0) / 1000)
    return out


def loaded_tree(data: list[bytes]) -> list[float]:
    src = BufferSource()
    runner = Runner(MISSION, {"lidar": src, "flags": StaticFlags(), "motors": RecordingSink()})
    return time_ticks(runner.tick, src, data)


def by_hand(data: list[bytes]) -> list[float]:
    py_trees.blackboard.Blackboard.clear()
    client = py_trees.blackboard.Client(name="bench")
    for k, v in INITIAL.items():
        client.register_key(k, access=py_trees.common.Access.WRITE)
        client.set(k, v)
    tree = py_trees.trees.BehaviourTree(hand_built())
    src = BufferSource()
    tree.setup(lidar=src, flags=StaticFlags(), motors=RecordingSink())
    return time_ticks(tree.root.tick_once, src, data)


def pct(xs: list[float], q: float) -> float:
    return statistics.quantiles(xs, n=100)[int(q) - 1]


def replay_rate(capture: Path) -> tuple[int, float]:
    from rowpilot.commands.replay import replay

    t0 = time.perf_counter()
    runner = replay(capture, MISSION, out=io.StringIO())
    return runner.count, runner.count / (time.perf_counter() - t0)


def port_access_cost(n: int = 50_000) -> tuple[float, float]:
    """µs per update of a leaf reading two ports and writing one: py_trees.ports get_input/_set_output vs the client."""
    from rowpilot.behaviours.base import Leaf, PortInformation, Status

    class ViaPorts(Leaf, register=False):
        INPUT_PORTS = {"readings": PortInformation(tuple), "direction": PortInformation(int)}
        OUTPUT_PORTS = {"goals": PortInformation(tuple)}
        WIRING = {"readings": keys.READINGS, "direction": keys.DIRECTION, "goals": keys.GOALS}

        def update(self) -> Status:
            self._set_output("goals", (self.get_input("readings")[0], self.get_input("direction")))
            return Status.SUCCESS

    class ViaClient(ViaPorts, register=False):
        def update(self) -> Status:
            bb = self.bb
            bb.goals = (bb.readings[0], bb.direction)
            return Status.SUCCESS

    py_trees.blackboard.Blackboard.clear()
    client = py_trees.blackboard.Client(name="bench")
    for k, v in ((keys.READINGS, (0,) * 9), (keys.DIRECTION, 0)):
        client.register_key(k, access=py_trees.common.Access.WRITE)
        client.set(k, v)
    out = []
    for cls in (ViaPorts, ViaClient):
        leaf = cls()
        leaf.wire()
        t0 = time.perf_counter()
        for _ in range(n):
            leaf.update()
        out.append((time.perf_counter() - t0) / n * 1e6)
    return out[0], out[1]


def guard_cost(data: list[bytes]) -> tuple[list[float], list[float]]:
    """The mission's tick through the Runner with and without the tree guard's check (rowpilot/tree_guard.py)."""
    src = BufferSource()
    runner = Runner(MISSION, {"lidar": src, "flags": StaticFlags(), "motors": RecordingSink()})
    with_guard = time_ticks(runner.tick, src, data)
    runner.guard.before_tick = runner.guard.after_tick = lambda: False  # type: ignore[method-assign]
    return with_guard, time_ticks(runner.tick, src, data)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--ticks", type=int, default=20_000)
    ap.add_argument("--capture", type=Path, default=Path(__file__).resolve().parents[1] / "tests/data/conformance/noise.capture.jsonl")
    args = ap.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"py_trees {version('py_trees')}")
    data = chunks(args.ticks)
    results = {}
    for rnd in range(3):  # interleave the two to share any drift of the machine
        for name, fn in (("mission.yaml (loader)", loaded_tree), ("same nodes by hand", by_hand)):
            results.setdefault(name, []).extend(fn(data)[1000:])  # drop warm-up
    for name, xs in results.items():
        print(f"{name:24s} median {statistics.median(xs):6.1f} µs   p99 {pct(xs, 99):6.1f} µs   ({len(xs)} ticks)")
    a, b = (statistics.median(results[n]) for n in results)
    print(f"framework overhead over hand-built: {100 * (a - b) / b:+.1f} % (median)")
    guarded, unguarded = [], []
    for rnd in range(3):
        g, u = guard_cost(data)
        guarded += g[1000:]
        unguarded += u[1000:]
    print(f"tree guard after each tick: median {statistics.median(guarded) - statistics.median(unguarded):+.1f} µs "
          f"({statistics.median(guarded):.1f} vs {statistics.median(unguarded):.1f} µs)")
    ports, client = port_access_cost()
    print(f"leaf update, 2 reads + 1 write: get_input/_set_output {ports:.1f} µs, ports' client {client:.1f} µs")
    if args.capture.exists():
        n, rate = replay_rate(args.capture)
        print(f"replay of {args.capture.name}: {n} ticks at {rate:,.0f} ticks/s (trace written)")


if __name__ == "__main__":
    main()
