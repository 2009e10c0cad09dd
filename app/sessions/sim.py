"""A tree driving the simulated robot, in lockstep: one control tick, then ``1/rate`` s of world.

Each tick the tree reads what the world produced during the previous
interval: the LIDAR bytes whose transmission finished by now, the flags
scheduled now (and any toggled by hand), and the clock, which is simulation
time. Its motor commands then drive the world for the next interval. Nothing
depends on the wall clock, so a run is a function of the field, the tree, the
rate and the seed.

With ``record`` the run writes a capture (replay-format.md) holding exactly
what the tree read each tick, including the ``clock``; ``rowpilot replay``
of it with the same tree writes the same trace as ``trace`` here.
"""

from __future__ import annotations

import math
import time as _time
from pathlib import Path
from typing import IO, Any, Callable

import py_trees

from rowpilot.core import keys
from rowpilot.app.deferral import atomic
from rowpilot.core.values import FEELER_INDEX
from rowpilot.core.capture import CaptureTick, CaptureWriter
from rowpilot.engine import DEFAULT_ENGINE
from rowpilot.app.help_calls import HelpWatch
from rowpilot.app.runner import Runner
from rowpilot.app.sessions.field_robot import check_built_for, robot_base
from rowpilot.app.sessions.operator import SimOperator
from rowpilot.sim.field import Field
from rowpilot.sim.lidar import LidarByteSource
from rowpilot.sim.metrics import Metrics
from rowpilot.sim.worlds import DEFAULT_WORLD, make_world
from rowpilot.app.trace_line import TraceEncoder
from rowpilot.trees import MISSION, LoadedTree, load_tree

STOP = 90  # the controller's own stop
_LF, _RF = FEELER_INDEX["leftSideFront"], FEELER_INDEX["rightSideFront"]


def tell_home(tree: LoadedTree, field: Field) -> None:
    """Tell the tree where home is, as an operator would, if it declares the keys (trees/field_go_home.yaml).

    The tree's ``/go_home/home_x`` and ``/go_home/home_aisle`` are relative
    to the start pose: metres along the rows the way the robot starts facing,
    and aisles to its right. Only initial values the tree declares are set, and none a sweep pinned.
    """
    told = {k for k in (keys.HOME_X, keys.HOME_AISLE) if k in tree.initial and k not in tree.pinned}
    if not told:
        return
    # In field coordinates (along the beds, and across them): the same numbers in a straight field.
    x0, y0 = field.to_field(field.start[0], field.start[1])
    hx, hy = field.to_field(field.home[0], field.home[1])
    h0 = field.start[2] - field.direction(x0)
    facing = 1 if math.cos(h0) >= 0 else -1
    pitch = field.pitch
    if keys.HOME_X in told:
        tree.initial[keys.HOME_X] = float(facing * (hx - x0))
    if keys.HOME_AISLE in told:
        tree.initial[keys.HOME_AISLE] = int(facing * (round(-hy / pitch) - round(-y0 / pitch)))


def tell_headland(tree: LoadedTree, field: Field) -> None:
    """Tell the tree the headland's depth, as an operator would declare it, if it declares ``/field/headland``.

    The headland beyond the bed ends is open ground the LIDAR cannot measure
    (nothing marks its edge); a farmer knows it. The field mission passes an
    obstacle in it with the room it leaves and counts it as the field
    (trees/field_mission.yaml's ``field/headland``). A value a sweep pinned stays.
    """
    if keys.FIELD_HEADLAND in tree.initial and keys.FIELD_HEADLAND not in tree.pinned:
        tree.initial[keys.FIELD_HEADLAND] = float(field.headland)


class SimMotors:
    """The MotorSink of the simulated tank: holds the servo commands the world is driven by."""

    def __init__(self) -> None:
        self.left = self.right = STOP
        self.held = False  # an operator stop (the web view's button): the treads get STOP whatever the tree says

    def output(self) -> tuple[int, int]:
        return (STOP, STOP) if self.held else (self.left, self.right)

    def command(self, left: int, right: int) -> None:
        self.left, self.right = int(left), int(right)

    def stop(self) -> None:
        self.command(STOP, STOP)


class SimFlags:
    """The FlagSource: the world's schedule, with ``toggle(name)`` flipping a flag by hand."""

    def __init__(self, world: Any) -> None:
        self.world = world
        self.manual: set[str] = set()
        self.last: frozenset[str] = frozenset()

    def toggle(self, name: str) -> None:
        self.manual ^= {name}

    def read(self) -> frozenset[str]:
        flags = self.world.flags()
        if self.manual:
            flags = flags ^ frozenset(self.manual)
        self.last = flags
        return flags


class Simulation:
    def __init__(
        self,
        field: Field,
        tree: str | Path | LoadedTree = MISSION,
        rate: float = 100.0,
        seed: int = 0,
        record: IO[str] | None = None,
        trace: IO[str] | None = None,
        render: bool = False,
        engine: str = DEFAULT_ENGINE,
        operator: float | None = None,
        world: str = DEFAULT_WORLD,
    ) -> None:
        if rate <= 0:
            raise ValueError("rate must be > 0")
        self.field = field
        self.rate = rate
        self.dt = 1.0 / rate
        self.seed = seed
        self.world_name = world
        # A World or a MujocoWorld (rowpilot.sim.worlds): the same interface, so typed Any (compiled, a
        # declared World would refuse the other).
        self.world: Any = make_world(world, field, seed)
        built = self.world
        self.clock: Callable[[], float] = lambda: built.time
        self.lidar = LidarByteSource(field.lidar, self.clock)
        self.flags = SimFlags(built)
        self.motors = SimMotors()
        # The mission's robot model takes the field's geometry (footprint, LIDAR mount: field_robot.py).
        if isinstance(tree, LoadedTree):
            check_built_for(tree, field)
        else:
            tree = load_tree(tree, robot_base=robot_base(field))
        tell_home(tree, field)
        tell_headland(tree, field)
        self.runner = Runner(
            tree, {"lidar": self.lidar, "flags": self.flags, "motors": self.motors, "clock": self.clock}, render=render,
            engine=engine,
        )
        self.metrics = Metrics(field)
        #: Calls for help as they start and end (the capture's "help", --on-help's listeners).
        self.help = HelpWatch()
        self.runner.after_tick.append(self.help)
        #: --operator SECONDS: answers each call for help after that many simulated seconds.
        self.operator: SimOperator | None = None if operator is None else SimOperator(self, operator)
        #: Per tick, for the plot's time series: t, leftSideFront, rightSideFront,
        #: turning goal, direction, rows picked, heading (rad).
        self.timeline: list[tuple[float, int, int, float, int, int, float]] = []
        self.capture = CaptureWriter(record) if record is not None else None
        self.trace_out = trace
        self._trace_line = TraceEncoder()  # json.dumps(runner.trace()), byte for byte, a third of its cost
        self.wall = 0.0

    def step(self) -> None:
        """One control tick, then one interval of the world."""
        runner, world = self.runner, self.world
        runner.tick()
        if self.capture is not None or self.trace_out is not None:
            with atomic:  # a stop signal never lands between this tick's capture line and its trace line
                if self.capture is not None:
                    t = world.time
                    failed = frozenset({keys.TREE_FAILED}) if runner.get(keys.TREE_FAILED) else frozenset()
                    self.capture.write(CaptureTick(self.lidar.last, self.flags.last, t=t, clock=t, faults=failed,
                                                   resolved=runner.resolved_this_tick, help=self.help.capture_value()))
                if self.trace_out is not None:
                    self.trace_out.write(self._trace_line(runner) + "\n")
        left, right = self.motors.output()  # (not a *-call: compiled, that builds a tuple and parses it again)
        measurements = world.advance(self.dt, left, right)
        self.lidar.push(measurements, world.sample_times)
        # The tick's outputs from the blackboard's storage itself (Runner.get's dict): seven calls of that
        # Python method cost about 8,000 instructions a step (benchmarks/instructions.py --parts).
        get: Callable[[str], Any] = py_trees.blackboard.Blackboard.storage.get
        self.metrics.update(world, get(keys.MODULE), get(keys.GO_HOME_STATE), self.flags.last, get(keys.HELP))
        r = get(keys.READINGS)
        self.timeline.append((world.time, r[_LF], r[_RF], get(keys.GOALS).turning, get(keys.DIRECTION),
                              get(keys.ROWS_PICKED), world.tank.state.heading))
        if self.operator is not None:
            self.operator.after_step()

    def run(self, duration: float, on_tick: Callable[["Simulation"], bool | None] | None = None) -> dict[str, Any]:
        """Run ``duration`` s of simulation time; ``on_tick`` returning True stops early. The result dict."""
        n = int(round(duration * self.rate))
        start = _time.perf_counter()
        step = self.step
        if on_tick is None:
            for _ in range(n):
                step()
        else:
            for _ in range(n):
                step()
                if on_tick(self):
                    break
        self.wall += _time.perf_counter() - start
        return self.result()

    def result(self) -> dict[str, Any]:
        w = self.world
        result = self.metrics.result(w.time, w.collisions, self.runner.get(keys.ROWS_PICKED), self.wall, w.pose)
        if self.operator is not None:
            result["operator"] = list(self.operator.actions)
        end = mission_end(self.runner.get)
        if end is not None:
            result["mission_end"] = end
        if self.world_name != DEFAULT_WORLD:
            result["world"] = self.world_name  # (absent for the 2D world: its metrics are as they were)
        return result

    def resolve_help(self) -> None:
        """The operator pressed "resolved" (the web page's control, the live view's ``r``)."""
        self.runner.resolve_help()

    def hold(self, held: bool) -> None:
        """Hold the motors at stop (True) or give them back to the tree (False)."""
        self.motors.held = held

    def close(self) -> None:
        self.runner.shutdown()


def mission_end(get: Callable[[str], Any]) -> dict[str, Any] | None:
    """What the field mission says of itself when the run ends: done, calling for help, or still at work.

    ``{"said": text, "state": field state, "aisles_done": n, "help": reason or None}``; None for a tree
    without the field mission's state (the original's). A robot that stands for ever must have said
    which: the run summary prints it, a sweep's table counts it.
    """
    state = get(keys.FIELD_STATE)
    if state is None:
        return None
    done, call = get(keys.AISLES_DONE), get(keys.HELP)
    reason = None if call is None else str(getattr(call, "reason", call))
    if reason is not None:
        said = f"calling for help: {reason}"
    elif state == "END":
        why = get(keys.FIELD_END)
        said = f"done: at the field's end after {done} aisles" + (f" ({why})" if why else "")
    else:
        said = f"at work: {get(keys.MODULE)}, field {state}, turn {get(keys.TURN_PHASE)}"
    return {"said": said, "state": state, "aisles_done": done, "help": reason}
