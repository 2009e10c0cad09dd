"""The runner's check after every tick: whatever the tree did, it cannot leave the motors driving.

A tick is *failed* when its root ends FAILURE, or when a motor sink that a
``MotorsOut`` writes to had none of its ``MotorsOut`` leaves tick (a sequence
that failed before reaching it, say). After a failed tick the guard writes the
controller's stop to every motor sink bound and raises ``/faults/tree_failed``.

Each ``MotorsOut`` is told, so ``/motors/command`` (and the trace) says what
the wire holds. The fault stays raised through the next tick, which keeps
``MotorsOut`` (it has the fault in ``stop_on``) at the stop; it is cleared
before the first tick after one that did not fail, so driving resumes one
tick after the tree works again, and a tree failing every other tick stays
stopped. The shipped
trees raise the same fault themselves, from a fallback that ticks when no
module ran, so their ``MotorsOut`` writes the stop within the failing tick.

This module checks statuses after the tick; it does not care how the root
was ticked.
"""

from __future__ import annotations

import logging
from collections import defaultdict
from typing import Any, Callable

import py_trees

from rowpilot.core import keys
from rowpilot.core.io import MotorSink
from rowpilot.behaviours.motors import MotorsOut

log = logging.getLogger("rowpilot.app.runner")

_FAILURE = py_trees.common.Status.FAILURE


class TreeGuard:
    """Stops every bound motor sink after a failed tick and raises ``/faults/tree_failed``.

    ``set_fault(key, value)`` writes the fault key (the runner's blackboard
    client). Call :meth:`before_tick` and :meth:`after_tick` around each tick.
    """

    def __init__(self, root: py_trees.behaviour.Behaviour, bindings: dict[str, Any],
                 set_fault: Callable[[str, bool], None]) -> None:
        self.root = root
        self.set_fault = set_fault
        by_sink: dict[str, list[MotorsOut]] = defaultdict(list)
        for node in root.iterate():
            if isinstance(node, MotorsOut):
                by_sink[node.sink_name].append(node)
        self.motor_leaves = list(by_sink.values())  # one group per sink: at least one of each must tick
        sinks = [leaf.sink for group in self.motor_leaves for leaf in group]
        # Every MotorSink bound, whether or not a MotorsOut writes to it (a custom leaf might).
        sinks += [v for v in bindings.values() if isinstance(v, MotorSink)]
        self.sinks = list({id(s): s for s in sinks if s is not None}.values())
        self.failed_ticks = 0
        self._carry = False  # the last tick failed: keep the fault raised for one more tick
        self._counts: list[list[int]] = []
        # The shipped trees have one MotorsOut: a plain attribute compare, not lists (the tick is ~25 µs).
        self._one = self.motor_leaves[0][0] if len(self.motor_leaves) == 1 and len(self.motor_leaves[0]) == 1 else None
        self._one_count = 0

    def before_tick(self) -> None:
        if self._carry:
            self._carry = False
        elif py_trees.blackboard.Blackboard.storage.get(keys.TREE_FAILED):
            self.set_fault(keys.TREE_FAILED, False)
        if self._one is not None:
            self._one_count = self._one.updates
        else:
            self._counts = [[leaf.updates for leaf in group] for group in self.motor_leaves]

    def after_tick(self) -> bool:
        """Check the tick just run; True (and the stop written) when it failed."""
        why = None
        if self.root.status is _FAILURE:
            tip = self.root.tip()
            why = f"the root failed (at {tip.name!r})" if tip is not None and tip is not self.root else "the root failed"
        elif self._one is not None:
            if self._one.updates == self._one_count:
                why = f"{self._one.name} did not tick"
        else:
            for group, before in zip(self.motor_leaves, self._counts):
                if all(leaf.updates == n for leaf, n in zip(group, before)):
                    why = f"{group[0].name} did not tick"
                    break
        if why is None:
            return False
        for sink in self.sinks:
            sink.stop()
        for group in self.motor_leaves:
            for leaf in group:
                leaf.note_external_stop()  # /motors/command says what the wire now holds
        self.set_fault(keys.TREE_FAILED, True)
        self._carry = True
        if self.failed_ticks == 0:
            log.warning("tree failed: %s; motors stopped, /faults/tree_failed raised", why)
        self.failed_ticks += 1
        return True
