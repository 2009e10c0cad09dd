"""fastsmall's per-tick paths written plainly, as they were before they were made cheaper: references for
differential tests (test_fast_small.py patches them in and compares runs byte for byte, and holds each fast
function equal to its reference on generated inputs).
"""

from __future__ import annotations

from rowpilot.behaviours.base import Status
from rowpilot.behaviours.motors import servo_commands
from rowpilot.core.values import MotorCommand


def first_true(self, aliases: list[str], keys: tuple[str, ...] | None = None) -> str | None:
    """``Leaf.first_true``: every key read through the leaf's client, ``keys`` ignored."""
    bb = self.bb
    for alias in aliases:
        try:
            if getattr(bb, alias):
                return alias
        except KeyError:
            continue
    return None


def any_flag_update(self) -> Status:
    """``AnyFlag.update``: the fault keys tested whether or not there are any, the listed flags made a set every tick."""
    bb = self.bb
    if self.flags_key:
        self.wanted = self.named | frozenset(bb.listed)
    if not self.wanted.isdisjoint(bb.flags):
        self.feedback_message = ", ".join(sorted(self.wanted & bb.flags))
        return Status.SUCCESS
    fault = self.first_true(self._fault_aliases)
    if fault is not None:
        self.feedback_message = f"fault {self.key_of(fault)}"
        return Status.SUCCESS
    self.feedback_message = ""
    return Status.FAILURE


def motors_update(self) -> Status:
    """``MotorsOut.update`` with the stop keys read through the client (``first_true`` without storage keys)."""
    assert self.sink is not None, "setup() binds the sink"
    self.updates += 1
    bb = self.bb
    raw = servo_commands(bb.goals, self.center, self.span, self.speed_multiplier, self.turn_gain)
    bb.raw = raw
    stopped = self.first_true(self._stop_aliases) is not None
    if stopped:
        cmd = self.stop_cmd
    else:
        left, right = int(raw[0]), int(raw[1])
        last = self.last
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
    return Status.SUCCESS


def patch(monkeypatch) -> None:
    """Put every plain formulation above in place of its fast path (tests/behaviours/test_fast_small.py)."""
    from rowpilot.behaviours.base import Leaf
    from rowpilot.behaviours.flags import AnyFlag
    from rowpilot.behaviours.motors import MotorsOut

    monkeypatch.setattr(Leaf, "first_true", first_true)
    monkeypatch.setattr(AnyFlag, "update", any_flag_update)
    monkeypatch.setattr(MotorsOut, "update", motors_update)
