"""py_trees decorators that read the clock bound at setup, never the wall clock.

py_trees' ``Timeout`` reads ``time.monotonic()``: in ``rowpilot sim`` a
timeout would then depend on the machine's speed. :class:`Timeout` is the
same decorator on the ``clock`` binding (simulated time in ``sim``, the
tick's monotonic time in ``run``, the capture's clock in ``replay``), so two
identical simulated runs time out on the same tick.
"""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees.common import Status

from rowpilot.core.io import Clock


class Timeout(py_trees.decorators.Timeout):
    """py_trees' Timeout on the bound clock: FAILURE once the child has run longer than ``duration`` s.

    Reads: the clock bound as ``clock``. Returns: the child's status, or FAILURE on timeout.
    """

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, duration: float = 5.0) -> None:
        super().__init__(name=name, child=child, duration=duration)
        self.clock: Clock | None = None

    def setup(self, **kwargs: Any) -> None:
        clock = kwargs.get("clock")
        if clock is None:
            raise RuntimeError(f"{self.name}: a timeout needs a clock bound as 'clock' "
                               "(the simulator and 'rowpilot run' bind one; a replayed capture needs 'clock' lines)")
        self.clock = clock

    def initialise(self) -> None:
        assert self.clock is not None, "setup() binds the clock"
        self.finish_time = self.clock() + self.duration
        self.feedback_message = ""

    def update(self) -> Status:
        assert self.clock is not None, "setup() binds the clock"
        now = self.clock()
        if self.decorated.status == Status.RUNNING and now > self.finish_time:
            self.feedback_message = "timed out"
            self.decorated.stop(Status.INVALID)
            return Status.FAILURE
        if self.decorated.status == Status.RUNNING:
            self.feedback_message = f"remaining {self.finish_time - now:.3f} s"
        else:
            self.feedback_message = "child finished before the timeout"
        return self.decorated.status


#: Decorators that can turn a child's status into RUNNING, or keep a child running.
_MAKES_RUNNING = (
    py_trees.decorators.SuccessIsRunning,
    py_trees.decorators.FailureIsRunning,
    py_trees.decorators.Retry,  # RUNNING while attempts remain
    py_trees.decorators.Repeat,  # RUNNING between successes
)
_NEVER_RUNNING = (py_trees.decorators.RunningIsFailure, py_trees.decorators.RunningIsSuccess)
#: py_trees' leaves that never return RUNNING (rowpilot's own say so with ``MAY_RUN = False``).
_INSTANT_LEAVES = (
    py_trees.behaviours.Success,
    py_trees.behaviours.Failure,
    py_trees.behaviours.Dummy,
    py_trees.behaviours.SetBlackboardVariable,
    py_trees.behaviours.CheckBlackboardVariableValue,
    py_trees.behaviours.CompareBlackboardVariables,
)


#: Decorators that turn the child's RUNNING into another status, stopping (invalidating) the running
#: child on every tick it runs: whatever sits below starts again at the next tick.
CONVERTS_RUNNING = _NEVER_RUNNING


def needs_running(node: py_trees.behaviour.Behaviour) -> list[py_trees.behaviour.Behaviour]:
    """The nodes at or under ``node`` that work only while they stay RUNNING from tick to tick.

    A timeout (its clock starts at ``initialise``), a composite with memory
    (it resumes the running child), ``retry`` and ``repeat`` (they count
    across ticks), and a leaf that says so with ``NEEDS_RUNNING = True`` (it
    keeps what it set up at ``initialise`` until ``terminate``). Under a
    decorator that converts RUNNING each of them is stopped and started again
    every tick. The search stops at such a decorator further down: what is
    under it is judged there.
    """
    if isinstance(node, CONVERTS_RUNNING):
        return []
    found: list[py_trees.behaviour.Behaviour] = []
    if isinstance(node, (py_trees.decorators.Timeout, py_trees.decorators.Retry, py_trees.decorators.Repeat)):
        found.append(node)
    elif isinstance(node, (py_trees.composites.Sequence, py_trees.composites.Selector)) and node.memory:
        found.append(node)
    elif not node.children and getattr(node, "NEEDS_RUNNING", False):
        found.append(node)
    for child in node.children:
        found += needs_running(child)
    return found


def may_run(node: py_trees.behaviour.Behaviour) -> bool:
    """Whether ``node`` can ever be RUNNING, judged from its shape (unknown leaves: yes)."""
    if isinstance(node, py_trees.decorators.Decorator):
        if isinstance(node, _MAKES_RUNNING):
            return True
        if isinstance(node, _NEVER_RUNNING):
            return False
        return may_run(node.decorated)
    if isinstance(node, py_trees.composites.Composite):
        return any(may_run(c) for c in node.children)
    if isinstance(node, _INSTANT_LEAVES):
        return False
    declared = getattr(node, "MAY_RUN", None)
    if declared is None:  # rowpilot's leaves all finish in the tick; a custom leaf may say MAY_RUN = False
        return not type(node).__module__.startswith("rowpilot.behaviours.")
    return bool(declared)
