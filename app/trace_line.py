"""A trace line's JSON text, written out without ``json.dumps``: the same bytes, a fraction of the time.

``json.dumps(runner.trace())`` spent 7–8 µs a tick building the dict and
encoding its twenty values (the C encoder is set up anew at each call), a
quarter of a replay's tick. :class:`TraceEncoder` writes the same text with one
f-string when every value has the type the keys declare (``core/keys.py``:
ints, strings or None, floats, a tuple of int readings); anything else (a
bool, a numpy number, NaN, a key never written) takes ``json.dumps`` itself,
so the text, or the error, is always what ``json.dumps`` gives.
"""

from __future__ import annotations

import functools
import json
from json.encoder import encode_basestring_ascii
from typing import Any

import py_trees

from rowpilot.core import keys
from rowpilot.core.values import Goals, MotorCommand

_MODULE, _PICKING, _GO_HOME = keys.MODULE, keys.PICKING_STATE, keys.GO_HOME_STATE
_DIRECTION, _NEXT_TURN, _ROWS = keys.DIRECTION, keys.NEXT_TURN, keys.ROWS_PICKED
_GOALS, _MOTORS, _RAW, _READINGS = keys.GOALS, keys.MOTORS, keys.MOTORS_RAW, keys.READINGS
_INT_ONLY = frozenset({int})
_INF = float("inf")


@functools.lru_cache(maxsize=None)
def _int_list(n: int) -> str:
    """The %-format of a JSON list of ``n`` ints: ``[%d, %d, ...]``."""
    return "[" + ", ".join(["%d"] * n) + "]"


class TraceEncoder:
    """``encode(runner)`` is ``json.dumps(runner.trace())``, byte for byte (tests/app/test_trace_line.py)."""

    def __init__(self) -> None:
        # LidarIn writes the same readings tuple while no feeler changed; a
        # tuple of ints cannot change, so its text is kept by identity.
        self._readings: Any = None
        self._readings_text = ""
        # The JSON of the module and state names seen (a handful): None and exact strs only.
        self._names: dict[str | None, str] = {None: "null"}

    def _name(self, value: Any) -> str | None:
        """A string or None as JSON (remembered); None for any other type (the caller falls back)."""
        if value is None:
            return "null"
        if type(value) is not str:
            return None
        text = self._names.get(value)
        if text is None:
            text = encode_basestring_ascii(value)
            if len(self._names) < 64:
                self._names[value] = text
        return text

    def __call__(self, runner: Any) -> str:
        s = py_trees.blackboard.Blackboard.storage
        names = self._names
        module, picking, go_home = s.get(_MODULE), s.get(_PICKING), s.get(_GO_HOME)
        module = names.get(module) if type(module) is str or module is None else None
        picking = names.get(picking) if type(picking) is str or picking is None else None
        go_home = names.get(go_home) if type(go_home) is str or go_home is None else None
        if module is None or picking is None or go_home is None:  # a name not seen yet, or not a name
            module, picking, go_home = self._name(s.get(_MODULE)), self._name(s.get(_PICKING)), self._name(s.get(_GO_HOME))
        readings = s.get(_READINGS, ())
        if readings is not self._readings:
            if type(readings) is tuple and set(map(type, readings)) <= _INT_ONLY:  # ints, no bool: %d writes them as JSON
                self._readings_text = _int_list(len(readings)) % readings
            else:
                self._readings_text = ""
            self._readings = readings
        direction, next_turn, rows = s.get(_DIRECTION), s.get(_NEXT_TURN), s.get(_ROWS)
        goals, motors, raw = s.get(_GOALS), s.get(_MOTORS), s.get(_RAW)
        tick = runner.count - 1
        if (module is None or picking is None or go_home is None or not self._readings_text or type(tick) is not int
                or type(direction) is not int or type(next_turn) is not int or type(rows) is not int
                or type(goals) is not Goals or type(motors) is not MotorCommand or type(raw) is not tuple or len(raw) != 2):
            return json.dumps(runner.trace())
        turning, forward = goals
        left, right = motors
        raw_left, raw_right = raw
        if (type(turning) is not float or type(forward) is not float or type(raw_left) is not float
                or type(raw_right) is not float or type(left) is not int or type(right) is not int
                or not (-_INF < turning < _INF and -_INF < forward < _INF and -_INF < raw_left < _INF and -_INF < raw_right < _INF)):
            return json.dumps(runner.trace())  # NaN and the infinities: json.dumps' own spelling
        return (f'{{"tick": {tick}, "module": {module}, "direction": {direction}, "next_turn": {next_turn}, '
                f'"rows_picked": {rows}, "readings": {self._readings_text}, '
                f'"goals": {{"turning": {turning!r}, "forward": {forward!r}}}, "motors": {{"left": {left}, "right": {right}}}, '
                f'"state": {{"picking": {picking}, "go_home": {go_home}}}, '
                f'"motors_raw": {{"left": {raw_left!r}, "right": {raw_right!r}}}}}')
