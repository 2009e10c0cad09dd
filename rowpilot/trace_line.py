"""A trace line's JSON text, written out without ``json.dumps``: the same bytes, a fraction of the time.

``json.dumps(runner.trace())`` spent 7–8 µs a tick building the dict and
encoding its twenty values (the C encoder is set up anew at each call), a
quarter of a replay's tick. :class:`TraceEncoder` writes the same text with one
f-string when every value has the type the keys declare (``behaviours/keys.py``:
ints, strings or None, floats, a tuple of int readings); anything else (a
bool, a numpy number, NaN, a key never written) takes ``json.dumps`` itself,
so the text, or the error, is always what ``json.dumps`` gives.
"""

from __future__ import annotations

import functools
import json
import math
from json.encoder import encode_basestring_ascii
from typing import Any

import py_trees

from rowpilot.behaviours import keys
from rowpilot.behaviours.values import Goals, MotorCommand

_STORAGE = py_trees.blackboard.Blackboard.storage  # cleared in place, never replaced
_isfinite = math.isfinite


_INT_ONLY = frozenset({int})


@functools.lru_cache(maxsize=None)
def _int_list(n: int) -> str:
    """The %-format of a JSON list of ``n`` ints: ``[%d, %d, ...]``."""
    return "[" + ", ".join(["%d"] * n) + "]"


def _text(value: Any) -> str | None:
    """A string or None as JSON; None for any other type (the caller falls back)."""
    if type(value) is str:
        return encode_basestring_ascii(value)
    return "null" if value is None else None


class TraceEncoder:
    """``encode(runner)`` is ``json.dumps(runner.trace())``, byte for byte (tests/test_trace_line.py)."""

    def __init__(self) -> None:
        # LidarIn writes the same readings tuple while no feeler changed; a
        # tuple of ints cannot change, so its text is kept by identity.
        self._readings: Any = None
        self._readings_text = ""

    def __call__(self, runner: Any) -> str:
        s = _STORAGE
        module, picking, go_home = _text(s.get(keys.MODULE)), _text(s.get(keys.PICKING_STATE)), _text(s.get(keys.GO_HOME_STATE))
        direction, next_turn, rows = s.get(keys.DIRECTION), s.get(keys.NEXT_TURN), s.get(keys.ROWS_PICKED)
        goals, motors, raw = s.get(keys.GOALS), s.get(keys.MOTORS), s.get(keys.MOTORS_RAW)
        readings = s.get(keys.READINGS, ())
        tick = runner.count - 1
        if readings is not self._readings:
            if type(readings) is tuple and set(map(type, readings)) <= _INT_ONLY:  # ints, no bool: %d writes them as JSON
                self._readings_text = _int_list(len(readings)) % readings
            else:
                self._readings_text = ""
            self._readings = readings
        if (module is None or picking is None or go_home is None or not self._readings_text or type(tick) is not int
                or type(direction) is not int or type(next_turn) is not int or type(rows) is not int
                or type(goals) is not Goals or type(motors) is not MotorCommand or type(raw) is not tuple or len(raw) != 2):
            return json.dumps(runner.trace())
        turning, forward = goals
        left, right = motors
        raw_left, raw_right = raw
        if (type(turning) is not float or type(forward) is not float or type(raw_left) is not float
                or type(raw_right) is not float or type(left) is not int or type(right) is not int
                or not (_isfinite(turning) and _isfinite(forward) and _isfinite(raw_left) and _isfinite(raw_right))):
            return json.dumps(runner.trace())
        return (f'{{"tick": {tick}, "module": {module}, "direction": {direction}, "next_turn": {next_turn}, '
                f'"rows_picked": {rows}, "readings": {self._readings_text}, '
                f'"goals": {{"turning": {turning!r}, "forward": {forward!r}}}, "motors": {{"left": {left}, "right": {right}}}, '
                f'"state": {{"picking": {picking}, "go_home": {go_home}}}, '
                f'"motors_raw": {{"left": {raw_left!r}, "right": {raw_right!r}}}}}')
