"""Tick cost of mission.yaml on both engines and on peer frameworks, depth scaling, replay and sim speed.

    python benchmarks/tick.py [--ticks N] [--rounds R] [--quick]
    python benchmarks/tick.py --pivot [FIELD ...] [--pivot-duration S] [--world 2d|mujoco]   # the pivot's ticks alone

Prints figures for docs/maintainers/performance.md; it asserts nothing. Everything is CPU time of
this thread (``time.thread_time_ns``) over batches of ticks, the variants
interleaved round by round so they share the machine's drift; figures are the
median over batches with the 10th–90th percentile spread.

The mission tick: the shipped ``mission.yaml`` on in-row input (each tick one
64-byte LIDAR chunk: five packets and a split one), the same ~18 of its 62
nodes ticked every time. Variants, all running the *same leaf objects*:

- rowpilot runner on stock py_trees (``--engine py_trees``);
- rowpilot runner on rowpilot.engine (the default), and the same with the
  tree guard's checks around each tick switched off (their cost);
- the same nodes built by hand in py_trees, ``root.tick_once()``;
- BehaviorTree.CPP 4 (behaviortreepy) and bonsai-bt, when installed: the same
  tree structure, each leaf a Python callback running the leaf's ``update()``;
- the floor: the leaves' ``update()`` called in plain Python in the order the
  tree ticks them, ``Set``/``Check`` as dictionary operations, no framework.
  Leaves read the blackboard through bound views (rowpilot.engine.bound)
  here, in the engine and in the peers alike.

The engine and the floor also run on a scan whose distances change a little
every turn: LidarIn averages a feeler window again only when a packet changed
one of its angles, which the steady scan never does.

The headland pivot's ticks (``--pivot``, and at the end of a full run): the
field mission's ticks while pivoting against following a row, median, p99
and max, and the scan match's share of them (the comment above
``pivot_ticks``; docs/mujoco.md's figures).

Replay: the tick loop over a capture read beforehand (as in earlier runs), and
``rowpilot replay CAPTURE --trace OUT`` as the command runs it in the process
(the strict check of every line, the streamed replay, the trace written), with
its start-up (tree loading, setup, the engine's build) measured apart.
"""

from __future__ import annotations

import argparse
import gc
import io
import operator
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any, Callable, NamedTuple

import py_trees
from py_trees.common import ComparisonExpression, Status

from rowpilot.core import keys
from rowpilot.behaviours.counters import Increment
from rowpilot.behaviours.direction import FlipNextTurn, SetDirection
from rowpilot.behaviours.flags import AnyFlag, FlagsIn
from rowpilot.behaviours.goals import GoalHandler, SetGoals
from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags
from rowpilot.behaviours.lidar import LidarIn
from rowpilot.behaviours.motors import MotorsOut
from rowpilot.behaviours.readings import InRow, ReadingInRange
from rowpilot.engine import Engine, bind_clients
from rowpilot.engine.bound import fast_update
from rowpilot.app.runner import Runner
from rowpilot.trees import FIELD_MISSION, MISSION
from rowpilot.core.wire.lidar_ascii import encode

Seq, Sel = py_trees.composites.Sequence, py_trees.composites.Selector
STORAGE = py_trees.blackboard.Blackboard.storage
REPO = Path(__file__).resolve().parents[1]
BATCH = 250


def chunks(n: int, varying: bool = False) -> list[bytes]:
    """n chunks of 64 bytes of a steady row scan (side-fronts ~1200 mm: in a row).

    ``varying``: every distance a few mm different each turn (a real scan), so
    LidarIn averages its feeler windows again (it does so only when a packet
    changed an angle of the window)."""
    stream = b"".join(encode(a % 360, (1200 if a % 360 in range(20, 340) else 2500) + (a * 7919 % 41 if varying else 0))
                      for a in range(n * 6))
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

# --- the variants: each returns (tick function, source) ---------------------------------------


def runner_variant(engine: str, guard: bool = True) -> tuple[Callable[[], Any], BufferSource, Any]:
    src = BufferSource()
    runner = Runner(MISSION, {"lidar": src, "flags": StaticFlags(), "motors": RecordingSink()}, engine=engine)
    if not guard:  # the tree guard's checks around each tick (app/tree_guard.py) switched off
        runner.guard.before_tick = runner.guard.after_tick = lambda: False  # type: ignore[method-assign]
    return runner.tick, src, runner.root


class _NoVisit(py_trees.visitors.VisitorBase):
    """A visitor that does nothing: what any visitor costs (the engine's visiting path)."""

    def __init__(self) -> None:
        super().__init__(full=False)

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        pass


def visitor_variant() -> tuple[Callable[[], Any], BufferSource, Any]:
    src = BufferSource()
    runner = Runner(MISSION, {"lidar": src, "flags": StaticFlags(), "motors": RecordingSink()}, engine="rowpilot")
    runner.tree.visitors.append(_NoVisit())
    return runner.tick, src, runner.root


def coverage_variant(btlog: bool = False, coverage: bool = True) -> tuple[Callable[[], Any], BufferSource, Any]:
    """The engine runner with ``--coverage``'s visitor and/or ``--btlog``'s logger on it (app/testing, app/loggers)."""
    import tempfile

    from rowpilot.app.loggers.attach import TransitionLog
    from rowpilot.app.testing import coverage as cov

    src = BufferSource()
    runner = Runner(MISSION, {"lidar": src, "flags": StaticFlags(), "motors": RecordingSink()}, engine="rowpilot")
    if coverage:
        cov.attach(runner, runner.loaded)
    if btlog:
        folder = tempfile.mkdtemp(prefix="rowpilot-bench-")
        log = TransitionLog(runner, lambda: runner.count * 0.02, btlog=Path(folder) / "bench.btlog")
        _OPEN_LOGS.append(log)
    return runner.tick, src, runner.root


_OPEN_LOGS: list[Any] = []  # closed after the round (their writer threads then stop)


def clock_variant() -> tuple[Callable[[], Any], BufferSource, Any]:
    """The engine runner with a clock bound: LidarIn also proves the scan, stamps angles, judges windows.

    The clock steps 5 ms a tick: 5.3 packets a tick is then a turn in 0.34 s, the simulator's LIDAR."""
    src = BufferSource()
    now = [0.0]
    runner = Runner(MISSION, {"lidar": src, "flags": StaticFlags(), "motors": RecordingSink(), "clock": lambda: now[0]}, engine="rowpilot")

    def tick() -> None:
        now[0] += 0.005
        runner.tick()

    return tick, src, runner.root


def by_hand() -> tuple[Callable[[], Any], BufferSource, Any]:
    py_trees.blackboard.Blackboard.clear()
    client = py_trees.blackboard.Client(name="bench")
    for k, v in INITIAL.items():
        client.register_key(k, access=py_trees.common.Access.WRITE)
        client.set(k, v)
    tree = py_trees.trees.BehaviourTree(hand_built())
    src = BufferSource()
    tree.setup(lidar=src, flags=StaticFlags(), motors=RecordingSink())
    return tree.root.tick_once, src, tree.root


def leaf_call(node: py_trees.behaviour.Behaviour) -> Callable[[], Status]:
    """The cheapest call of a leaf's logic: its update, py_trees' blackboard leaves without debug strings."""
    return fast_update(node) or node.update


def floor() -> tuple[Callable[[], Any], BufferSource, Any]:
    """mission.yaml's in-row path with no framework: the leaves' updates and plain Python control flow."""
    _, src, root = runner_variant("py_trees")
    bind_clients(root)
    decide_or_stop, motors = root.children
    lidar, flags, goals, module = decide_or_stop.children[0].children
    idle, go_home, picking = module.children
    straight = picking.children[1].children[0]
    lu, fu, gu, mu = lidar.update, flags.update, goals.update, motors.update
    iu, hu = idle.children[0].update, go_home.children[0].update
    su, ru = straight.children[1].update, straight.children[2].children[0].update
    success, s, module_key, state_key = Status.SUCCESS, STORAGE, keys.MODULE, keys.PICKING_STATE

    def tick() -> None:
        lu()
        fu()
        gu()
        if iu() is success or hu() is success:
            raise RuntimeError("the floor covers the in-row path only")
        s[module_key] = "Picking"
        if s[state_key] == "STRAIGHT":
            su()
            if ru() is not success:
                s[state_key] = "TURNING"
        mu()

    return tick, src, root


def behaviortreepy_variant() -> tuple[Callable[[], Any], BufferSource, Any]:
    import behaviortreepy as bt

    _, src, root = runner_variant("py_trees")
    bind_clients(root)
    factory = bt.BehaviorTreeFactory()
    to_bt = {Status.SUCCESS: bt.NodeStatus.SUCCESS, Status.FAILURE: bt.NodeStatus.FAILURE, Status.RUNNING: bt.NodeStatus.RUNNING}
    count = [0]

    def xml(node: py_trees.behaviour.Behaviour) -> str:
        if isinstance(node, Seq):
            return "<Sequence>" + "".join(map(xml, node.children)) + "</Sequence>"
        if isinstance(node, Sel):
            return "<Fallback>" + "".join(map(xml, node.children)) + "</Fallback>"
        if isinstance(node, py_trees.decorators.Inverter):
            return "<Inverter>" + xml(node.decorated) + "</Inverter>"
        assert not node.children, type(node)
        name = f"Leaf{count[0]}"
        count[0] += 1
        call = leaf_call(node)
        factory.register_simple_action(name, lambda _node=None, call=call: to_bt[call()])
        return f"<{name}/>"

    tree = factory.create_tree_from_text(f'<root BTCPP_format="4"><BehaviorTree ID="Main">{xml(root)}</BehaviorTree></root>')
    return tree.tick_once, src, tree


def bonsai_variant() -> tuple[Callable[[], Any], BufferSource, Any]:
    import bonsai_bt as bs

    _, src, root = runner_variant("py_trees")
    bind_clients(root)
    to_bs = {Status.SUCCESS: (bs.Status.Success, 0.0), Status.FAILURE: (bs.Status.Failure, 0.0), Status.RUNNING: bs.RUNNING}
    calls: list[Callable[[], Status]] = []

    def build(node: py_trees.behaviour.Behaviour) -> Any:
        if isinstance(node, Seq):
            return bs.Sequence([build(c) for c in node.children], memory=False)
        if isinstance(node, Sel):
            return bs.Select([build(c) for c in node.children], memory=False)
        if isinstance(node, py_trees.decorators.Inverter):
            return bs.Invert(build(node.decorated))
        calls.append(leaf_call(node))
        return bs.Action(len(calls) - 1)

    tree = bs.BT(build(root), {})

    def callback(args: Any, _board: Any) -> Any:
        return to_bs[calls[args.action]()]

    def tick() -> None:
        tree.tick(0.0, callback)
        if tree.is_finished():  # bonsai stops ticking a finished root until it is reset
            tree.reset_bt()

    return tick, src, tree


def peer_versions() -> dict[str, str]:
    out = {}
    for dist in ("behaviortreepy", "bonsai-bt"):
        try:
            out[dist] = version(dist)
        except PackageNotFoundError:
            pass
    return out


# --- measuring ------------------------------------------------------------------------------------


def batches(tick: Callable[[], Any], src: BufferSource, data: list[bytes], warm: int = 500) -> list[float]:
    """µs of CPU per tick, one figure per batch of BATCH ticks (after ``warm`` warm-up ticks)."""
    clock = time.thread_time_ns
    push = src.push
    for chunk in data[:warm]:
        push(chunk)
        tick()
    out = []
    for i in range(warm, len(data) - BATCH + 1, BATCH):
        part = data[i:i + BATCH]
        t0 = clock()
        for chunk in part:
            push(chunk)
            tick()
        out.append((clock() - t0) / BATCH / 1000)
    return out


def spread(xs: list[float]) -> str:
    q = statistics.quantiles(xs, n=10)
    return f"{statistics.median(xs):7.1f} µs  (p10–p90 {q[0]:.1f}–{q[-1]:.1f}, {len(xs)} batches)"


VARYING = "the same, distances varying every turn"
COVERAGE = "the same, --coverage on"
VISITOR = "the same, a visitor that does nothing"
BTLOG = "the same, --btlog on (this thread's part)"
FLOOR_VARYING = "the floor, distances varying every turn"


def mission(ticks: int, rounds: int) -> dict[str, list[float]]:
    data, varying = chunks(ticks), chunks(ticks, varying=True)
    variants: dict[str, Callable[[], tuple]] = {
        "runner, stock py_trees (--engine py_trees)": lambda: runner_variant("py_trees"),
        "runner, rowpilot.engine (default)": lambda: runner_variant("rowpilot"),
        VARYING: lambda: runner_variant("rowpilot"),
        "the same, clock bound (LIDAR freshness judged)": clock_variant,
        "the same without the tree guard's checks": lambda: runner_variant("rowpilot", guard=False),
        VISITOR: visitor_variant,
        COVERAGE: coverage_variant,
        BTLOG: lambda: coverage_variant(btlog=True, coverage=False),
        "the same, --coverage and --btlog": lambda: coverage_variant(btlog=True),
        "same nodes by hand, py_trees tick_once": by_hand,
        "leaf logic in plain Python (floor)": floor,
        FLOOR_VARYING: floor,
    }
    peers = peer_versions()
    if "behaviortreepy" in peers:
        variants[f"BehaviorTree.CPP (behaviortreepy {peers['behaviortreepy']})"] = behaviortreepy_variant
    if "bonsai-bt" in peers:
        variants[f"bonsai-bt {peers['bonsai-bt']}"] = bonsai_variant
    results: dict[str, list[float]] = {}
    for _ in range(rounds):
        for name, make in variants.items():
            tick, src, _ = make()
            results.setdefault(name, []).extend(batches(tick, src, varying if name in (VARYING, FLOOR_VARYING) else data))
            for log in _OPEN_LOGS:
                log.close()
            _OPEN_LOGS.clear()
    return results


def btlog_writer_cost(ticks: int) -> tuple[float, int]:
    """µs of CPU per tick the --btlog writer thread spends (process CPU less this thread's), and the records written."""
    tick, src, _ = coverage_variant(btlog=True, coverage=False)
    log = _OPEN_LOGS.pop()
    data = chunks(ticks)
    p0, t0 = time.process_time_ns(), time.thread_time_ns()
    for chunk in data:
        src.push(chunk)
        tick()
    log.close()  # the writer's last drain counted too
    other = (time.process_time_ns() - p0) - (time.thread_time_ns() - t0)
    return other / ticks / 1000, log.btlog.written


def chain(depth: int, leaf: type = py_trees.behaviours.Success) -> py_trees.behaviour.Behaviour:
    node: py_trees.behaviour.Behaviour = leaf(name="leaf")
    for i in range(depth):
        node = Seq(f"s{i}", memory=False, children=[node])
    return node


def per_node(tick: Callable[[], Any], nodes: int, budget_ns: int) -> list[float]:
    """ns of CPU per node per tick, over batches sized to about ``budget_ns`` each."""
    clock = time.thread_time_ns
    t0 = clock()
    tick()
    n = max(3, int(budget_ns / max(clock() - t0, 1)))
    out = []
    for _ in range(7):
        t0 = clock()
        for _ in range(n):
            tick()
        out.append((clock() - t0) / n / nodes)
    return out


def depth_scaling(depths: list[int], rounds: int) -> dict[tuple[str, int], list[float]]:
    sys.setrecursionlimit(max(10_000, 4 * max(depths) + 1000))  # py_trees' generators nest one frame per level
    out: dict[tuple[str, int], list[float]] = {}
    for _ in range(rounds):
        for depth in depths:
            root = chain(depth)
            engine = Engine(root)
            out.setdefault(("rowpilot.engine", depth), []).extend(per_node(engine.tick, depth + 1, 20_000_000))
            root = chain(depth)
            out.setdefault(("py_trees", depth), []).extend(per_node(root.tick_once, depth + 1, 20_000_000))
    return out


def replay_rates(capture: Path, rounds: int) -> dict[tuple[str, bool], list[float]]:
    """Ticks per CPU second of ``replay()``'s loop, without and with the trace written (tree loading not counted).

    The capture is read beforehand: this is the tick loop alone (see :func:`replay_command` for the reading)."""
    from rowpilot.core.capture import CapturePlayer, read_capture
    from rowpilot.app.trace_line import TraceEncoder

    lines = read_capture(capture)
    out: dict[tuple[str, bool], list[float]] = {}
    for _ in range(rounds):
        for engine in ("py_trees", "rowpilot"):
            for trace in (False, True):
                player = CapturePlayer(lines)
                runner = Runner(MISSION, {**player.bindings(), "motors": RecordingSink()}, engine=engine)
                sink = io.StringIO()
                trace_line = TraceEncoder()  # what replay writes with: json.dumps(runner.trace())'s bytes
                t0 = time.thread_time_ns()
                for tick in player:
                    for key in tick.faults:
                        runner.set_fault(key, True)
                    runner.tick()
                    if trace:
                        sink.write(trace_line(runner) + "\n")
                    for key in tick.faults:
                        runner.set_fault(key, False)
                out.setdefault((engine, trace), []).append(runner.count / ((time.thread_time_ns() - t0) / 1e9))
    return out


def replay_command(capture: Path, rounds: int) -> tuple[list[float], list[float], list[float]]:
    """``rowpilot replay CAPTURE --trace OUT`` as the command runs it, in the process: ``replay()`` (the strict
    check of every line, then the streamed replay writing the trace, to /dev/null), CPU time. Ticks per second
    with its start (loading the tree, setting it up, building the engine, measured alone and taken off) and
    with it; and the start in ms."""
    from rowpilot.core.capture import CapturePlayer, CaptureReader
    from rowpilot.app.commands.replay import _Discard, replay

    rates, whole, starts = [], [], []
    for _ in range(rounds):
        t0 = time.thread_time_ns()
        Runner(MISSION, {**CapturePlayer(CaptureReader(capture)).bindings(), "motors": _Discard()})
        start = time.thread_time_ns() - t0
        with open(os.devnull, "w", encoding="utf-8") as out:
            t0 = time.thread_time_ns()
            runner = replay(capture, MISSION, out=out)
            spent = time.thread_time_ns() - t0
        rates.append(runner.count / ((spent - start) / 1e9))
        whole.append(runner.count / (spent / 1e9))
        starts.append(start / 1e6)
    return rates, whole, starts


def sim_figures(duration: float, engine: str) -> dict[str, float]:
    """Headless mission.yaml on the default field at 100 Hz: real-time factor, and the tree and world per tick."""
    from rowpilot.sim.field import load_field
    from rowpilot.app.sessions.sim import Simulation

    sim = Simulation(load_field(), MISSION, rate=100.0, seed=0, engine=engine)
    tree_ns: list[int] = []
    clock = time.perf_counter_ns
    tick = sim.runner.tick

    def timed_tick() -> None:
        t0 = clock()
        tick()
        tree_ns.append(clock() - t0)

    lidar_ns: list[int] = []
    lidar = next(n for n in sim.runner.root.iterate() if isinstance(n, LidarIn))
    lidar_update = lidar.update

    def timed_lidar() -> Status:
        t0 = clock()
        r = lidar_update()
        lidar_ns.append(clock() - t0)
        return r

    t0 = time.thread_time_ns()
    sim.run(duration)  # untimed first: the real-time factor
    cpu = (time.thread_time_ns() - t0) / 1e9
    # The world is timed as the step less the tree: the compiled build's World and Simulation are native
    # classes whose methods cannot be wrapped on an instance (their attributes are read-only).
    sim.runner.tick = timed_tick  # type: ignore[method-assign]
    lidar.update = timed_lidar  # type: ignore[method-assign]
    if sim.runner.engine is not None:
        sim.runner.engine.recompile()  # the engine calls the update it found when built
    timed = min(30.0, duration)
    t1 = clock()
    sim.run(timed)
    step_ns = (clock() - t1) / (timed * 100)
    sim.close()
    return {"x_real_time": duration / cpu, "tree_us": statistics.median(tree_ns) / 1000,
            "world_us": (step_ns - statistics.mean(tree_ns)) / 1000, "tick_total_us": cpu / (duration * 100) * 1e6,
            "lidar_us": statistics.median(lidar_ns) / 1000}


def sim_process(engine: str, duration: float = 300.0) -> float:
    """`rowpilot sim --tree mission.yaml` as a user runs it (at 100 Hz, imports included): simulated s per CPU s."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.executable, "-m", "rowpilot", "sim", "--quiet", "--engine", engine, "--tree", str(MISSION),
                    "--duration", f"{duration:g}"], check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return duration / ((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))


def guard_cost(n: int = 200_000) -> float:
    """µs of CPU per tick for the tree guard's check (app/tree_guard.py) on mission.yaml, measured alone."""
    src = BufferSource()
    runner = Runner(MISSION, {"lidar": src, "flags": StaticFlags(), "motors": RecordingSink()})
    src.push(chunks(1)[0])
    runner.tick()
    guard, motors_out = runner.guard, runner.guard.motor_leaves[0][0]
    before, after = guard.before_tick, guard.after_tick
    t0 = time.thread_time_ns()
    for _ in range(n):
        before()
        motors_out.updates += 1  # as if MotorsOut ticked
        after()
    return (time.thread_time_ns() - t0) / 1e3 / n


def port_access_cost(n: int = 50_000) -> dict[str, float]:
    """µs of CPU per update of a leaf reading two ports and writing one, three ways."""
    from rowpilot.behaviours.base import Leaf, PortInformation
    from rowpilot.engine.bound import bound_view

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
    out = {}
    for name, cls, bind in (("get_input/_set_output", ViaPorts, False), ("the ports' py_trees client", ViaClient, False),
                            ("a bound view (the engine)", ViaClient, True)):
        leaf = cls()
        leaf.wire()
        if bind:
            leaf.bb = bound_view(leaf.bb)
        t0 = time.thread_time_ns()
        for _ in range(n):
            leaf.update()
        out[name] = (time.thread_time_ns() - t0) / n / 1000
    return out


def read_capture_lines(capture: Path) -> list[Any]:
    from rowpilot.core.capture import read_capture

    return read_capture(capture)


# -- The headland pivot's ticks (issue 19's bound): no tick may be late ------------------------------------
#
# On real hardware the tree ticks at 50-100 Hz (10-20 ms a tick), and a tick that overruns makes the
# next one act on stale data. The closed-loop pivot (PivotTo, estimation/pivot.py) measures its drift by
# laying each new scan on the pivot's first (estimation/scanmatch.py) inside the tick, so the pivot's
# ticks are the ones to watch: the field mission (`rowpilot sim FIELD --seed 0` as the command runs it,
# 100 Hz) with every runner.tick() timed by this thread's CPU, sorted by what the tree was doing
# (/field/state and /turn/phase before and after the tick): "pivoting" (PIVOT_OUT, PIVOT_IN),
# "following" (FOLLOW), "other" (the rest of the turn, the end). Also the scan match's own share of a
# tick ("match work": PivotControl._work, a tick's budgeted steps, or a whole match without a budget)
# and the scans that came while a match was under way (not matched). Targets: the worst pivoting tick
# at most 2 ms at a load of about 1, no tick over 5 ms.

PIVOT_FIELDS = ("default.yaml", "variants/nav_single_plants.yaml")  # sim/fields/: single plants, the sparse scene
PIVOT_PHASES = ("PIVOT_OUT", "PIVOT_IN")


def _tick_class(get: Callable[[str], Any]) -> str:
    state = get(keys.FIELD_STATE)
    if state == "FOLLOW":
        return "following"
    if state == "TURN" and get(keys.TURN_PHASE) in PIVOT_PHASES:
        return "pivoting"
    return "other"


def _timed(fn: Callable[..., Any], into: list[float]) -> Callable[..., Any]:
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        t0 = time.thread_time_ns()
        try:
            return fn(*args, **kwargs)
        finally:
            into.append((time.thread_time_ns() - t0) / 1e6)
    return wrapper


class PivotTicks(NamedTuple):
    ticks: dict[str, list[float]]  # class -> ms of CPU a tick
    work: list[float]  # ms a call of the scan match's work (budgeted steps, or a whole match)
    worst: dict[str, float]  # class -> simulated s of its worst tick
    scans: tuple[int, int]  # scans observed in pivots, and of them not matched (a match under way)


def pivot_ticks(field: str, duration: float, world: str, seed: int = 0) -> PivotTicks:
    """The field mission's ticks on ``field``, timed and sorted by class (the comment above).

    The match's work is ``PivotControl._work`` where it exists (a budgeted share of a match, this
    branch), else ``match_scans`` and ``reference`` as pivot.py calls them (a checkout before the
    bound: run this script with that checkout's interpreter to measure it)."""
    from rowpilot.app.sessions.sim import Simulation
    from rowpilot.estimation import pivot as pivot_module
    from rowpilot.sim.field import load_field

    work: list[float] = []
    scans = [0, 0]
    control = pivot_module.PivotControl
    saved_observe = control.observe
    patched = ([(control, "_work")] if hasattr(control, "_work")
               else [(pivot_module, "match_scans"), (pivot_module, "reference")])
    saved = [(owner, name, getattr(owner, name)) for owner, name in patched]

    def observe(self: Any, points: Any, psi: float) -> Any:
        scans[0] += 1
        scans[1] += getattr(self, "_job", None) is not None
        return saved_observe(self, points, psi)

    for owner, name, fn in saved:
        setattr(owner, name, _timed(fn, work))
    control.observe = observe  # type: ignore[method-assign]
    try:
        sim = Simulation(load_field(field), FIELD_MISSION, rate=100.0, seed=seed,
                         **({} if world == "2d" else {"world": world}))
        runner, get = sim.runner, sim.runner.get
        tick = runner.tick
        out: dict[str, list[float]] = {"pivoting": [], "following": [], "other": []}
        worst: dict[str, tuple[float, float]] = {}  # class -> (ms, simulated s) of its worst tick

        def timed() -> None:
            before = _tick_class(get)
            t0 = time.thread_time_ns()
            tick()
            spent = (time.thread_time_ns() - t0) / 1e6
            after = _tick_class(get)
            kind = "pivoting" if "pivoting" in (before, after) else before  # a pivot's first and last count
            out[kind].append(spent)
            if spent > worst.get(kind, (0.0, 0.0))[0]:
                worst[kind] = (spent, sim.world.time)

        runner.tick = timed  # type: ignore[method-assign]
        # As `rowpilot run` does before its first tick (app/commands/run.py): what setup built is kept out of the
        # collector's full passes, or one of them (12-34 ms here) lands in some tick and is not the tree's cost.
        gc.collect()
        gc.freeze()
        try:
            sim.run(duration, on_tick=lambda s: s.runner.get(keys.FIELD_STATE) == "END")
        finally:
            gc.unfreeze()
        sim.close()
    finally:
        for owner, name, fn in saved:
            setattr(owner, name, fn)
        control.observe = saved_observe  # type: ignore[method-assign]
    return PivotTicks(out, work, {k: w[1] for k, w in worst.items()}, (scans[0], scans[1]))


def _quantile(xs: list[float], q: float) -> float:
    s = sorted(xs)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


def pivot_table(name: str, figures: PivotTicks) -> str:
    lines = [f"  {name}", f"    {'':12} {'n':>7} {'median':>8} {'p99':>8} {'max':>8} {'>2 ms':>6} {'>5 ms':>6}"]
    for kind, xs in [*figures.ticks.items(), ("match work", figures.work)]:
        if not xs:
            lines.append(f"    {kind:12} {0:>7}")
            continue
        lines.append(f"    {kind:12} {len(xs):>7} {statistics.median(xs):8.3f} {_quantile(xs, 0.99):8.3f} {max(xs):8.3f} "
                     f"{sum(x > 2 for x in xs):>6} {sum(x > 5 for x in xs):>6}")
    lines.append("    worst tick at " + ", ".join(f"{k} {t:.2f} s" for k, t in figures.worst.items())
                 + f"; scans in pivots {figures.scans[0]}, not matched (a match under way) {figures.scans[1]}")
    return "\n".join(lines)


def pivot_section(fields: list[str], duration: float, world: str) -> None:
    from rowpilot.sim.field import FIELDS_DIR

    print(f"\nthe headland pivot's ticks: the field mission, seed 0, {world} world, up to {duration:g} s a field, "
          f"ms of CPU a tick; load average {os.getloadavg()[0]:.2f} at its start:")
    for f in fields:
        path = f if Path(f).exists() else str(FIELDS_DIR / f)
        print(pivot_table(f"{Path(path).stem} ({world})", pivot_ticks(path, duration, world)))
    print(f"  load average {os.getloadavg()[0]:.2f} at its end")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ticks", type=int, default=6_000, help="ticks per variant per round (default 6000)")
    ap.add_argument("--rounds", type=int, default=5, help="interleaved rounds (default 5)")
    ap.add_argument("--quick", action="store_true", help="fewer ticks and rounds, 10 simulated s: a smoke run, not figures")
    ap.add_argument("--capture", type=Path, default=REPO / "tests/data/conformance/noise.capture.jsonl")
    ap.add_argument("--pivot", nargs="*", metavar="FIELD", help="only the headland pivot's ticks, on these fields "
                    "(under sim/fields/ or a path; default: " + ", ".join(PIVOT_FIELDS) + ")")
    ap.add_argument("--pivot-duration", type=float, default=400.0, help="simulated s a field for --pivot (default 400: "
                    "three headland turns on the default field; 65 with --quick)")
    ap.add_argument("--world", default="2d", choices=("2d", "mujoco"), help="the world --pivot runs in (default 2d)")
    args = ap.parse_args()
    if args.quick:
        args.ticks, args.rounds, args.pivot_duration = 2_000, 2, 65.0
    if args.pivot is not None:
        pivot_section(args.pivot or list(PIVOT_FIELDS[:1] if args.quick else PIVOT_FIELDS), args.pivot_duration, args.world)
        return
    peers = peer_versions()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"py_trees {version('py_trees')}; peers: {', '.join(f'{k} {v}' for k, v in peers.items()) or 'none installed'}")
    print("CPU time of this thread; median over batches (10th–90th percentile), variants interleaved.\n")

    print(f"mission.yaml tick, in-row input ({args.rounds} rounds × {args.ticks} ticks, batches of {BATCH}):")
    results = mission(args.ticks, args.rounds)
    engine_name = "runner, rowpilot.engine (default)"
    base = statistics.median(results[engine_name])
    floor_m = statistics.median(results["leaf logic in plain Python (floor)"])
    for name, xs in results.items():
        m = statistics.median(xs)
        print(f"  {name:44s} {spread(xs)}   ×{m / base:5.2f} of the engine, ×{m / floor_m:5.2f} of the floor")
    print(f"  engine / floor: {base / floor_m:.2f} (distances varying: "
          f"{statistics.median(results[VARYING]) / statistics.median(results[FLOOR_VARYING]):.2f})   stock / engine: "
          f"{statistics.median(results['runner, stock py_trees (--engine py_trees)']) / base:.1f}")

    print(f"  the tree guard's check after each tick: {guard_cost():.2f} µs (measured alone)")
    cov_m, log_m = statistics.median(results[COVERAGE]), statistics.median(results[BTLOG])
    visit_m = statistics.median(results[VISITOR])
    writer, written = btlog_writer_cost(args.ticks)
    print(f"  --coverage: +{cov_m - base:.1f} µs a tick (×{cov_m / base:.2f}; any visitor: +{visit_m - base:.1f}); --btlog: +{log_m - base:.1f} µs on the tick "
          f"thread (×{log_m / base:.2f}), and its writer thread {writer:.1f} µs a tick ({written} transitions "
          f"for {args.ticks} ticks); both off is the engine's line above")

    depths = [10, 100, 1000]
    print("\ncost per node of a chain of Sequences over one Success leaf (ns of CPU per node per tick):")
    scaling = depth_scaling(depths, rounds=max(1, args.rounds // 2))
    for engine in ("rowpilot.engine", "py_trees"):
        row = {d: statistics.median(scaling[(engine, d)]) for d in depths}
        cells = "   ".join(f"depth {d}: {row[d]:7.0f}" for d in depths)
        print(f"  {engine:16s} {cells}   1000-deep / 10-deep: ×{row[1000] / row[10]:.2f}")

    if args.capture.exists():
        rates = replay_rates(args.capture, rounds=max(3, args.rounds))
        print(f"\nreplay of {args.capture.name} ({len(read_capture_lines(args.capture))} ticks; the tick loop, CPU):")
        for (engine, trace), xs in rates.items():
            what = "--trace written" if trace else "no --trace"
            print(f"  {engine:16s} {what:16s} {statistics.median(xs):9,.0f} ticks/s  ({min(xs):,.0f}–{max(xs):,.0f})")
        for capture in sorted(args.capture.parent.glob("*.capture.jsonl")):
            if capture.name.startswith("demo"):
                continue  # demo.yaml's capture: not mission.yaml's input
            rates_c, whole, starts = replay_command(capture, rounds=max(3, args.rounds))
            print(f"  `rowpilot replay {capture.name} --trace OUT` (replay(): check, replay, trace): "
                  f"{statistics.median(rates_c):,.0f} ticks/s ({min(rates_c):,.0f}–{max(rates_c):,.0f}) past its start "
                  f"of {statistics.median(starts):.1f} ms; {statistics.median(whole):,.0f} with it")

    _, _, root = runner_variant("rowpilot")
    builds = []
    for _ in range(7):
        t0 = time.thread_time_ns()
        engine = Engine(root)
        builds.append((time.thread_time_ns() - t0) / 1e6)
    lines = sum(src.count("\n") for src in engine.sources)
    print(f"\nbuilding the engine for mission.yaml (binding, closures, {lines} generated lines): "
          f"{statistics.median(builds):.1f} ms (once at start, and at each hot reload)")

    print("\na leaf's update with 2 port reads and 1 write:")
    for name, us in port_access_cost().items():
        print(f"  {name:28s} {us:5.2f} µs")

    seconds = 10.0 if args.quick else 300.0
    print(f"\nrowpilot sim: mission.yaml, default field, {seconds:g} s at 100 Hz, headless (CPU):")
    for engine in ("py_trees", "rowpilot"):
        f = sim_figures(seconds, engine)
        print(f"  {engine:16s} {f['x_real_time']:6.1f}× real time; per tick {f['tick_total_us']:6.1f} µs: "
              f"tree {f['tree_us']:6.1f} µs (LidarIn {f['lidar_us']:5.1f}, medians), world and the rest "
              f"{f['world_us']:6.1f} µs (mean), over {min(30.0, seconds):g} s")
    for engine in ("py_trees", "rowpilot"):
        print(f"  `rowpilot sim --engine {engine}` as a process, imports included: "
              f"{sim_process(engine, seconds):6.1f}× real time")
    pivot_section(list(PIVOT_FIELDS[:1] if args.quick else PIVOT_FIELDS), args.pivot_duration, args.world)


if __name__ == "__main__":
    main()
