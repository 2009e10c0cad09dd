"""Motor output: goals -> two servo commands, written to the motor sink only when changed."""

from __future__ import annotations

from typing import Any

import py_trees

from rowpilot.core import keys
from rowpilot.behaviours.base import SUCCESS, KeyName, Leaf, PortInformation, Status, binding
from rowpilot.core.io import MotorSink
from rowpilot.core.values import Goals, MotorCommand
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel, servo_commands

__all__ = ["MotorsOut", "servo_commands"]


class MotorsOut(Leaf):
    """Map the goals to two servo commands and write them when either changed.

    The robot model's mapping (``robot.goals``, ``robot.command``):
    ``left = int(neutral - span*(forward*speed_multiplier - turn_gain*turning))``
    and ``right`` with ``+``, truncated toward zero as the original did. When
    any key in ``stop_on`` is True the command is ``robot.command.stop``
    instead (the controller's real stop; the original's Idle leaves 95, which
    some controllers creep at). ``setup`` writes the stop, then the command
    for zero goals, as the original's start-up (stop, then Idle once) did.

    Reads: ``goals``, the ``stop_on`` fault keys (unwritten counts as False).
    Writes: ``command`` (the last command written), ``raw`` (the untruncated
    commands of this tick), the motor sink bound as ``sink``.
    Returns: SUCCESS. ``updates`` counts its ticks: the runner checks after
    each tick that one MotorsOut per sink ran (app/tree_guard.py).

    Args:
        sink: binding name of the motor sink.
        stop_on: fault keys that force the stop command.
    """

    INPUT_PORTS = {"goals": PortInformation(Goals, description="the goals to drive: turning -1..1, forward -1..1")}
    OUTPUT_PORTS = {"command": PortInformation(MotorCommand, description="the servo command last written (left, right)"),
                    "raw": PortInformation(tuple, description="this tick's servo commands before truncation")}
    WIRING = {"goals": keys.GOALS, "command": keys.MOTORS, "raw": keys.MOTORS_RAW}

    def __init__(
        self,
        name: str | None = None,
        sink: str = "motors",
        stop_on: list[KeyName] = [keys.LIDAR_STALE, keys.TICK_LATE, keys.LINK_DOWN, keys.TREE_FAILED],
        robot: RobotModel = DEFAULT_ROBOT,
    ) -> None:
        super().__init__(name)
        self.sink_name = sink
        self.robot = robot
        self.center, self.span = robot.command.neutral, robot.command.span
        self.speed_multiplier, self.turn_gain = robot.goals.speed_multiplier, robot.goals.turn_gain
        self.stop_cmd = MotorCommand(robot.command.stop, robot.command.stop)
        self.stop_keys = list(stop_on)
        self.sink: MotorSink | None = None
        self.updates = 0  # ticks run; the runner's guard compares it before and after a tick

    def wire(self, remap: dict[str, str] | None = None, namespace: str = "/") -> None:
        super().wire(remap, namespace)
        self._stop_aliases = [f"stop_{i}" for i in range(len(self.stop_keys))]
        for alias, key in zip(self._stop_aliases, self.stop_keys):
            self.register_extra(alias, key, py_trees.common.Access.READ)
        self._stop_keys = self.storage_keys(self._stop_aliases)

    def setup(self, **kwargs: Any) -> None:
        self.sink = binding(kwargs, self.sink_name, self, "motor sink")
        rest = MotorCommand(self.center, self.center)
        self.sink.command(*self.stop_cmd)
        self.sink.command(*rest)
        self.last = rest
        self._message_of: MotorCommand | None = None  # the command self._message was written for
        self._message = ""
        self.bb.command = rest
        self.bb.raw = (float(self.center), float(self.center))

    def update(self) -> Status:
        assert self.sink is not None, "setup() binds the sink"
        self.updates += 1
        bb = self.bb
        raw = servo_commands(bb.goals, self.center, self.span, self.speed_multiplier, self.turn_gain)
        bb.raw = raw
        stopped = self.first_true(self._stop_aliases, self._stop_keys) is not None
        if stopped:
            cmd = self.stop_cmd
        else:
            left, right = int(raw[0]), int(raw[1])
            last = self.last
            # The same command as last tick (most ticks): keep its object and its message.
            cmd = last if left == last.left and right == last.right else MotorCommand(left, right)
        if cmd is not self.last and cmd != self.last:
            if stopped:
                self.sink.stop()
            else:
                self.sink.command(*cmd)
            self.last = cmd
            bb.command = cmd
        if cmd is not self._message_of:
            self._message = f"L{cmd.left} R{cmd.right}"
            self._message_of = cmd
        self.feedback_message = self._message
        return SUCCESS

    def note_external_stop(self) -> None:
        """The sink was stopped from outside the tree (the runner's guard): the stop is now the last command."""
        self.last = self.stop_cmd
        self.bb.command = self.stop_cmd
