"""What a scenario expects of a run: conditions over the blackboard, the flags, the world and the metrics.

A condition is one line of text, ``LEFT [OP RIGHT]``:

- a blackboard key, ``/go_home/phase`` (or ``module``: a bare name that is
  a key once ``/`` is put in front);
- a flag, ``armBusy`` (true while raised), or its edges ``basketFull
  raised`` / ``basketFull cleared`` (true on the tick it changed);
- ``motors stopped``: both servo commands in the robot's deadband (the
  controller's stop to the formula's zero, 90..95 unless the field says);
- ``collision``: a collision began this tick (at the end: any collision);
- in a simulation, the world: ``t``, ``tick``, ``x``, ``y``, ``heading``
  (deg), ``region`` ("aisle 2", "headland far", ...), ``aisle`` (null
  outside an aisle), ``collisions`` (so far), ``distance_to_home`` (m);
  in a replay, ``t`` (the capture's clock) and ``tick``;
- at the end only, a metric of the run (``rowpilot sim --metrics``):
  ``aisles_completed``, ``go_home_episodes.0.arrived_s``, with ``*`` for
  every item of a list (``go_home_episodes.*.resumed_in_aisle_left``; a
  list with no item fails) and ``len(...)`` for its length.

OP is one of ``== != < <= > >= in``, ``not in``; RIGHT is a value (YAML:
``GoHome``, ``3``, ``true``, ``[A, B]``, ``'quoted text'``) or a name as
above (``aisles_completed == aisles``). ``not`` in front negates; ``and``
and ``or`` join conditions (``and`` binds tighter; no parentheses). A value
compared with a state key must be one of its values (``keys.py``).

The expectation kinds (:data:`KINDS`) check a condition at every tick
(``always``, ``never``, both with ``while`` and a ``from``/``to`` window),
at some tick (``eventually``, optionally ``before``), at a time (``at``),
within a span after each occurrence of an event (``within`` ... ``after``),
or at the end (``at_end``). Each reports the first tick it broke at, with
the values it saw there.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable

import yaml

from rowpilot.app.runner import show_value
from rowpilot.core import keys as keymod
from rowpilot.core.values import FLAG_NAMES
from rowpilot.core.yamlfile import FileError, MarkedDict, Where, did_you_mean

KINDS = ("always", "never", "eventually", "within", "at", "at_end")
#: The fields each kind takes beside its own (``name`` labels any of them).
FIELDS: dict[str, tuple[str, ...]] = {
    "always": ("while", "from", "to"),
    "never": ("while", "from", "to"),
    "eventually": ("before",),
    "within": ("after", "expect"),
    "at": ("expect",),
    "at_end": (),
}
OPERATORS = ("==", "!=", "<=", ">=", "<", ">", "not in", "in")
#: World values in a simulation (each tick); a replay has only ``t`` and ``tick``.
LIVE_SIM = ("t", "tick", "x", "y", "heading", "region", "aisle", "collisions", "distance_to_home")
LIVE_REPLAY = ("t", "tick")
#: The top-level metrics of a simulated run (Metrics.result; tests/app/testing checks this list against it).
METRICS = ("field", "sim_time", "ticks", "aisles", "aisles_completed", "aisle_runs", "headland_turns_attempted",
           "headland_turns_completed", "headland_turns", "collisions", "collision_list", "min_clearance_cm",
           "min_clearance_at", "min_clearance_in_aisles_cm", "cross_track_cm", "cross_track_interior_cm",
           "heading_error_deg", "heading_error_interior_deg", "distance_m", "rows_picked", "left_field",
           "final_pose", "module_seconds", "go_home", "go_home_episodes", "aisles_covered", "interventions",
           "m_per_intervention")
#: The metrics of a replayed capture (the end of the replay).
METRICS_REPLAY = ("ticks", "sim_time")
DEADBAND = (90.0, 95.0)

_DURATION = re.compile(r"^\s*(\d+(?:\.\d*)?|\.\d+)\s*(s|sec|secs|seconds?|ms|min|ticks?)?\s*$")
_NAME = re.compile(r"^[A-Za-z_/][\w/.*]*$")
_MISSING = object()


class ExpressionError(Exception):
    """A condition that cannot be read; the scenario loader adds ``file:line:col``."""


# -- spans of time ---------------------------------------------------------------------


@dataclass(frozen=True)
class Span:
    """A span written ``2 s``, ``100 ms``, ``1 min``, ``3 ticks`` (a bare number is seconds)."""

    seconds: float | None = None
    ticks: int | None = None
    text: str = ""

    def in_ticks(self, rate: float) -> int:
        if self.ticks is not None:
            return self.ticks
        assert self.seconds is not None
        return max(0, math.ceil(self.seconds * rate - 1e-9))


def parse_span(value: Any) -> Span:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if not math.isfinite(value) or value < 0:
            raise ExpressionError(f"a span of time is 0 or more seconds, not {value!r}")
        return Span(seconds=float(value), text=f"{value:g} s")
    m = _DURATION.match(str(value)) if isinstance(value, str) else None
    if m is None:
        raise ExpressionError(f"a span of time is written '2 s', '100 ms', '1 min' or '3 ticks', not {value!r}")
    number, unit = float(m.group(1)), (m.group(2) or "s")
    text = value.strip()
    if unit.startswith("tick"):
        if number != int(number):
            raise ExpressionError(f"a count of ticks is a whole number, not {m.group(1)}")
        return Span(ticks=int(number), text=text)
    scale = {"ms": 0.001, "min": 60.0}.get(unit, 1.0)
    return Span(seconds=number * scale, text=text)


# -- what one tick shows ---------------------------------------------------------------


@dataclass
class Observation:
    """What a tick left (or, with ``metrics``, what the whole run did), for the conditions to read."""

    tick: int
    t: float
    storage: dict[str, Any]
    flags: frozenset[str] = frozenset()
    previous_flags: frozenset[str] = frozenset()
    live: Callable[[str], Any] | None = None
    new_collisions: list[Any] = field(default_factory=list)
    metrics: dict[str, Any] | None = None
    deadband: tuple[float, float] = DEADBAND


class Operand:
    text: str = ""

    def value(self, obs: Observation) -> Any:  # pragma: no cover - every operand overrides it
        raise NotImplementedError

    def shown(self, obs: Observation) -> list[str]:
        """``name = value`` for the failure line."""
        return [f"{self.text} = {_show(self.value(obs))}"]


@dataclass
class Literal(Operand):
    literal: Any
    text: str = ""

    def value(self, obs: Observation) -> Any:
        return self.literal

    def shown(self, obs: Observation) -> list[str]:
        return []


@dataclass
class Key(Operand):
    key: str
    text: str = ""

    def value(self, obs: Observation) -> Any:
        return obs.storage.get(self.key, _MISSING)

    def shown(self, obs: Observation) -> list[str]:
        return [f"{self.key} = {_show(self.value(obs))}"]


@dataclass
class Live(Operand):
    name: str
    text: str = ""

    def value(self, obs: Observation) -> Any:
        if obs.metrics is not None and self.name in obs.metrics and self.name not in ("t", "tick"):
            return obs.metrics[self.name]
        if self.name == "t":
            return round(obs.t, 6)
        if self.name == "tick":
            return obs.tick
        return obs.live(self.name) if obs.live is not None else _MISSING


@dataclass
class Metric(Operand):
    path: tuple[str, ...]
    length: bool = False
    text: str = ""

    def value(self, obs: Observation) -> Any:
        values = self.values(obs)
        return values[0] if len(values) == 1 and "*" not in self.path else values

    def values(self, obs: Observation) -> list[Any]:
        """Every value the path names (``*`` fans out over a list); _MISSING where a step is absent."""
        found: list[Any] = [obs.metrics if obs.metrics is not None else {}]
        for step in self.path:
            nxt: list[Any] = []
            for v in found:
                if step == "*":
                    nxt.extend(v if isinstance(v, list) else [_MISSING])
                elif isinstance(v, dict):
                    nxt.append(v.get(step, _MISSING))
                elif isinstance(v, list) and step.lstrip("-").isdigit() and -len(v) <= int(step) < len(v):
                    nxt.append(v[int(step)])
                else:
                    nxt.append(_MISSING)
            found = nxt
        if self.length:
            return [len(v) if isinstance(v, (list, dict)) else _MISSING for v in found]
        return found


@dataclass
class Flag(Operand):
    flag: str
    edge: str = ""  # "", "raised" or "cleared"
    text: str = ""

    def value(self, obs: Observation) -> Any:
        now = self.flag in obs.flags
        if self.edge == "raised":
            return now and self.flag not in obs.previous_flags
        if self.edge == "cleared":
            return not now and self.flag in obs.previous_flags
        return now

    def shown(self, obs: Observation) -> list[str]:
        return [f"{keymod.FLAGS} = {_show(obs.flags)}"]


@dataclass
class MotorsStopped(Operand):
    text: str = "motors stopped"

    def value(self, obs: Observation) -> Any:
        command = obs.storage.get(keymod.MOTORS)
        if command is None:
            return True  # nothing commanded yet: MotorsOut's setup wrote the stop
        lo, hi = obs.deadband
        return all(lo <= c <= hi for c in (command.left, command.right))

    def shown(self, obs: Observation) -> list[str]:
        lo, hi = obs.deadband
        return [f"{keymod.MOTORS} = {_show(obs.storage.get(keymod.MOTORS))} (stopped: {lo:g}..{hi:g})"]


@dataclass
class Collision(Operand):
    text: str = "collision"

    def value(self, obs: Observation) -> Any:
        if obs.metrics is not None:
            return bool(obs.metrics.get("collisions"))
        return bool(obs.new_collisions)

    def shown(self, obs: Observation) -> list[str]:
        if obs.metrics is not None:
            return [f"collisions = {obs.metrics.get('collisions')}"]
        return [f"collision with {c.what} at ({c.x:.2f}, {c.y:.2f})" for c in obs.new_collisions] or ["no collision"]


# -- conditions ------------------------------------------------------------------------


class Condition:
    text: str = ""

    def holds(self, obs: Observation) -> bool:  # pragma: no cover
        raise NotImplementedError

    def operands(self) -> list[Operand]:  # pragma: no cover
        raise NotImplementedError

    def shown(self, obs: Observation) -> list[str]:
        out: list[str] = []
        for op in self.operands():
            for line in op.shown(obs):
                if line not in out:
                    out.append(line)
        return out


def _compare(op: str, a: Any, b: Any) -> bool:
    if a is _MISSING or b is _MISSING:
        return op == "!=" if (a is _MISSING) != (b is _MISSING) else op == "=="
    if isinstance(a, tuple) and isinstance(b, list):  # a YAML list against a tuple (Goals(0, 0) == [0, 0])
        b = tuple(b)
    try:
        if op == "==":
            return bool(a == b)
        if op == "!=":
            return bool(a != b)
        if op == "in":
            return a in b
        if op == "not in":
            return a not in b
        if a is None or b is None:
            return False
        return bool({"<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b}[op])
    except TypeError:
        return False


@dataclass
class Compare(Condition):
    left: Operand
    op: str
    right: Operand
    text: str = ""

    def holds(self, obs: Observation) -> bool:
        right = self.right.value(obs)
        if isinstance(self.left, Metric):
            values = self.left.values(obs)
            return bool(values) and all(_compare(self.op, v, right) for v in values)
        return _compare(self.op, self.left.value(obs), right)

    def operands(self) -> list[Operand]:
        return [self.left, self.right]


@dataclass
class Truth(Condition):
    operand: Operand
    text: str = ""

    def holds(self, obs: Observation) -> bool:
        if isinstance(self.operand, Metric):
            values = self.operand.values(obs)
            return bool(values) and all(v is not _MISSING and bool(v) for v in values)
        v = self.operand.value(obs)
        return v is not _MISSING and bool(v)

    def operands(self) -> list[Operand]:
        return [self.operand]


@dataclass
class Not(Condition):
    inner: Condition
    text: str = ""

    def holds(self, obs: Observation) -> bool:
        return not self.inner.holds(obs)

    def operands(self) -> list[Operand]:
        return self.inner.operands()


@dataclass
class AllOf(Condition):
    parts: list[Condition]
    text: str = ""

    def holds(self, obs: Observation) -> bool:
        return all(p.holds(obs) for p in self.parts)

    def operands(self) -> list[Operand]:
        return [o for p in self.parts for o in p.operands()]


@dataclass
class AnyOf(AllOf):
    def holds(self, obs: Observation) -> bool:
        return any(p.holds(obs) for p in self.parts)


@dataclass(frozen=True)
class Context:
    """What names mean for one scenario: its tree's keys, its world, and whether metrics may be read."""

    known_keys: frozenset[str]
    key_values: dict[str, tuple[Any, ...]]
    simulated: bool
    at_end: bool = False

    def live_names(self) -> tuple[str, ...]:
        return LIVE_SIM if self.simulated else LIVE_REPLAY

    def metric_names(self) -> tuple[str, ...]:
        return METRICS if self.simulated else METRICS_REPLAY

    def ending(self) -> "Context":
        return Context(self.known_keys, self.key_values, self.simulated, True)


def parse_condition(text: Any, ctx: Context) -> Condition:
    """A condition from its text (see the module docstring); ExpressionError says what is wrong."""
    if isinstance(text, bool):
        raise ExpressionError("a condition is text such as 'module == GoHome', not a bare true/false")
    if not isinstance(text, str) or not text.strip():
        raise ExpressionError(f"a condition is text such as 'module == GoHome', not {text!r}")
    src = " ".join(text.split())
    for word, cls in ((" or ", AnyOf), (" and ", AllOf)):
        parts = _split(src, word)
        if len(parts) > 1:
            return cls([parse_condition(p, ctx) for p in parts], text=src)
    if src.startswith("not "):
        inner = parse_condition(src[4:], ctx)
        return Not(inner, text=src)
    m = re.search(r"\s(==|!=|<=|>=|<|>|not in|in)\s", f" {src} ")
    if m is None:
        if re.search(r"(?<![<>=!])=(?!=)", src):
            raise ExpressionError(f"{src!r}: compare with '==', not '='")
        return Truth(_operand(src, ctx, left=True), text=src)
    op = m.group(1)
    left_text, right_text = src[:m.start()].strip(), src[m.end() - 1:].strip()
    if not left_text or not right_text:
        raise ExpressionError(f"{src!r}: '{op}' needs something on each side")
    left = _operand(left_text, ctx, left=True)
    right = _operand(right_text, ctx, left=False)
    if isinstance(left, (Flag, MotorsStopped, Collision)):
        raise ExpressionError(f"{src!r}: {left.text!r} is true or false; write it alone (or 'not {left.text}')")
    if isinstance(left, Key) and isinstance(right, Literal) and op in ("==", "!=", "in", "not in"):
        _check_values(left.key, right.literal, op, ctx)
    if isinstance(left, Key) and isinstance(right, Literal) and op in ("<", "<=", ">", ">="):
        declared = keymod.KEYS.get(left.key)
        if declared is not None and declared.type in ("int", "float") and not _is_number(right.literal):
            raise ExpressionError(f"{src!r}: {left.key} is a number; compare it with one, not {right.literal!r}")
    return Compare(left, op, right, text=src)


def _split(src: str, word: str) -> list[str]:
    """``src`` cut at ``word`` outside quotes (``'a and b'`` stays whole)."""
    parts, quote, start, i = [], "", 0, 0
    while i < len(src):
        ch = src[i]
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif src.startswith(word, i):
            parts.append(src[start:i])
            i += len(word)
            start = i
            continue
        i += 1
    parts.append(src[start:])
    return [p.strip() for p in parts]


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_values(key: str, literal: Any, op: str, ctx: Context) -> None:
    values = ctx.key_values.get(key)
    if not values:
        return
    items = literal if op in ("in", "not in") and isinstance(literal, list) else [literal]
    if op in ("in", "not in") and not isinstance(literal, list):
        raise ExpressionError(f"'{op}' takes a list of values, [A, B], not {literal!r}")
    for v in items:
        if v not in values:
            guess = did_you_mean(str(v), [str(x) for x in values]) if isinstance(v, str) else ""
            raise ExpressionError(f"{v!r} is not a value of {key} ({', '.join(map(str, values))}){guess}")


def _operand(text: str, ctx: Context, left: bool) -> Operand:
    """A name (key, flag, world value, metric) or, on the right, a YAML value."""
    words = text.split()
    if len(words) == 2 and words[0] in FLAG_NAMES and words[1] in ("raised", "cleared"):
        return Flag(words[0], words[1], text=text)
    if text in ("motors stopped", "motors stop"):
        return MotorsStopped()
    if text == "collision":
        return Collision()
    lm = re.fullmatch(r"len\((.+)\)", text)
    if lm:
        inner = _operand(lm.group(1).strip(), ctx, left=True)
        if not isinstance(inner, Metric):
            raise ExpressionError(f"len() takes a metric of the run that is a list (go_home_episodes), not {lm.group(1)!r}")
        return Metric(inner.path, True, text=text)
    named = _name(text, ctx, left)
    if named is not None:
        return named
    if left:
        raise ExpressionError(f"unknown name {text!r}{_guess(text, ctx)}: a key (/module), a flag (armBusy, "
                              "'basketFull raised'), 'motors stopped', 'collision', a world value "
                              f"({', '.join(ctx.live_names())}) or, at the end, a metric")
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        raise ExpressionError(f"{text!r} is not a value (quote text with spaces: 'aisle 2')") from None
    if isinstance(value, dict):
        raise ExpressionError(f"{text!r}: compare with a value or a list, not a mapping")
    return Literal(value, text=text)


def _name(text: str, ctx: Context, left: bool) -> Operand | None:
    if not _NAME.match(text):
        return None
    if text.startswith("/"):
        if text not in ctx.known_keys:
            raise ExpressionError(f"unknown blackboard key {text!r}{did_you_mean(text, set(ctx.known_keys))}")
        return Key(text, text=text)
    if text in FLAG_NAMES and left:
        return Flag(text, text=text)
    if text in ctx.live_names():
        return Live(text, text=text)
    if "/" + text in ctx.known_keys:
        return Key("/" + text, text=text)
    head = text.split(".", 1)[0]
    if head in ctx.metric_names():
        if not ctx.at_end:
            raise ExpressionError(f"{text!r} is a metric of the whole run: only 'at_end' can read it")
        return Metric(tuple(text.split(".")), text=text)
    if "/" in text and left:
        raise ExpressionError(f"unknown blackboard key {text!r}; a key starts with '/'")
    return None


def _guess(text: str, ctx: Context) -> str:
    names = set(FLAG_NAMES) | set(ctx.live_names()) | set(ctx.metric_names()) | {k.lstrip("/") for k in ctx.known_keys}
    return did_you_mean(text.lstrip("/"), names)


def _show(v: Any) -> str:
    if v is _MISSING:
        return "(unset)"
    if isinstance(v, list):
        return "[" + ", ".join(_show(x) for x in v) + "]"
    return show_value(v)


# -- expectations ----------------------------------------------------------------------


@dataclass
class Broken:
    """Where an expectation broke: the tick, its time, what was expected, and the values seen there."""

    tick: int
    t: float
    message: str
    values: list[str]


class Expectation:
    """One item of ``expect:``; ``on_tick`` each tick, ``finish`` once with the run's end (and metrics)."""

    kind: str = ""

    def __init__(self, text: str, where: Where, index: int) -> None:
        self.text = text  # as written, for the report
        self.where = where
        self.index = index
        self.broken: Broken | None = None
        self.rate = 100.0

    def start(self, rate: float) -> None:
        self.rate = rate
        self.broken = None

    def on_tick(self, obs: Observation) -> None:
        pass

    def finish(self, obs: Observation) -> None:
        pass

    def _break(self, obs: Observation, message: str, values: Iterable[str]) -> None:
        if self.broken is None:
            self.broken = Broken(obs.tick, obs.t, message, list(values))


class _Window:
    """The ``while``/``from``/``to`` of always and never."""

    def __init__(self, guard: Condition | None, start: float | None, end: float | None) -> None:
        self.guard, self.start, self.end = guard, start, end

    def applies(self, obs: Observation) -> bool:
        if self.start is not None and obs.t < self.start - 1e-9:
            return False
        if self.end is not None and obs.t > self.end + 1e-9:
            return False
        return self.guard is None or self.guard.holds(obs)

    def shown(self, obs: Observation) -> list[str]:
        return self.guard.shown(obs) if self.guard is not None else []


class Always(Expectation):
    kind = "always"

    def __init__(self, text: str, where: Where, index: int, cond: Condition, window: _Window) -> None:
        super().__init__(text, where, index)
        self.cond, self.window = cond, window

    def on_tick(self, obs: Observation) -> None:
        if self.broken is None and self.window.applies(obs) and not self.cond.holds(obs):
            self._break(obs, f"'{self.cond.text}' does not hold", self.cond.shown(obs) + self.window.shown(obs))


class Never(Always):
    kind = "never"

    def on_tick(self, obs: Observation) -> None:
        if self.broken is None and self.window.applies(obs) and self.cond.holds(obs):
            self._break(obs, f"'{self.cond.text}' holds", self.cond.shown(obs) + self.window.shown(obs))


class Eventually(Expectation):
    kind = "eventually"

    def __init__(self, text: str, where: Where, index: int, cond: Condition, before: float | None) -> None:
        super().__init__(text, where, index)
        self.cond, self.before = cond, before
        self.seen = False

    def start(self, rate: float) -> None:
        super().start(rate)
        self.seen = False

    def on_tick(self, obs: Observation) -> None:
        if self.seen or self.broken is not None:
            return
        if self.before is not None and obs.t > self.before + 1e-9:
            self._break(obs, f"'{self.cond.text}' did not hold by {self.before:g} s", self.cond.shown(obs))
        elif self.cond.holds(obs):
            self.seen = True

    def finish(self, obs: Observation) -> None:
        if not self.seen:
            self._break(obs, f"'{self.cond.text}' never held (the run ended)", self.cond.shown(obs))


class At(Expectation):
    kind = "at"

    def __init__(self, text: str, where: Where, index: int, when: float, cond: Condition) -> None:
        super().__init__(text, where, index)
        self.when, self.cond = when, cond
        self.done = False

    def start(self, rate: float) -> None:
        super().start(rate)
        self.done = False

    def on_tick(self, obs: Observation) -> None:
        if not self.done and obs.t >= self.when - 1e-9:
            self.done = True
            if not self.cond.holds(obs):
                self._break(obs, f"at {self.when:g} s '{self.cond.text}' does not hold", self.cond.shown(obs))

    def finish(self, obs: Observation) -> None:
        if not self.done:
            self._break(obs, f"the run ended before {self.when:g} s", [])


class Within(Expectation):
    """After each tick the event holds (and did not the tick before), the condition within the span.

    A span in seconds is measured on the run's clock (a replay's capture
    clock), one in ticks by counting ticks: ``within: 0 ticks`` is the same tick.
    """

    kind = "within"

    def __init__(self, text: str, where: Where, index: int, span: Span, event: Condition, cond: Condition) -> None:
        super().__init__(text, where, index)
        self.span, self.event, self.cond = span, event, cond
        self.pending: list[tuple[int, float]] = []  # (tick, time) of each occurrence not yet met
        self.was = False

    def start(self, rate: float) -> None:
        super().start(rate)
        self.pending, self.was = [], False

    def _late(self, obs: Observation, tick: int, t: float) -> bool:
        if self.span.ticks is not None:
            return obs.tick >= tick + self.span.ticks
        return obs.t >= t + (self.span.seconds or 0.0) - 1e-9

    def on_tick(self, obs: Observation) -> None:
        if self.broken is not None:
            return
        now = self.event.holds(obs)
        if now and not self.was:
            self.pending.append((obs.tick, obs.t))
        self.was = now
        if not self.pending:
            return
        if self.cond.holds(obs):
            self.pending.clear()
            return
        tick, since = self.pending[0]
        if self._late(obs, tick, since):
            self._break(obs, f"'{self.cond.text}' not seen within {self.span.text} after '{self.event.text}' "
                        f"at tick {tick} ({since:.3f} s)", self.cond.shown(obs))

    def finish(self, obs: Observation) -> None:
        if self.broken is None and self.pending:
            tick, since = self.pending[0]
            self._break(obs, f"the run ended {obs.t - since:.3f} s after '{self.event.text}' at tick {tick} "
                        f"({since:.3f} s), before '{self.cond.text}' was seen (within {self.span.text})",
                        self.cond.shown(obs))


class AtEnd(Expectation):
    kind = "at_end"

    def __init__(self, text: str, where: Where, index: int, cond: Condition) -> None:
        super().__init__(text, where, index)
        self.cond = cond

    def finish(self, obs: Observation) -> None:
        if not self.cond.holds(obs):
            self._break(obs, f"at the end '{self.cond.text}' does not hold", self.cond.shown(obs))


# -- reading ``expect:`` items ---------------------------------------------------------------


def _at(item: MarkedDict, name: str) -> Where:
    return item.at(name)


def _cond(item: MarkedDict, name: str, ctx: Context) -> Condition:
    try:
        return parse_condition(item[name], ctx)
    except ExpressionError as exc:
        raise FileError(_at(item, name), str(exc)) from None


def _seconds(item: MarkedDict, name: str) -> float:
    try:
        span = parse_span(item[name])
    except ExpressionError as exc:
        raise FileError(_at(item, name), str(exc)) from None
    if span.seconds is None:
        raise FileError(_at(item, name), f"'{name}' is a time in seconds, not a count of ticks")
    return span.seconds


def read_expectation(item: Any, where: Where, index: int, ctx: Context) -> Expectation:
    """One ``expect:`` item; FileError at its ``file:line:col`` if it cannot be read."""
    if not isinstance(item, MarkedDict):
        raise FileError(where, f"an expectation is a mapping with one of: {', '.join(KINDS)}")
    kinds = [k for k in item if k in KINDS]
    if not kinds:
        first = str(next(iter(item), ""))
        raise FileError(item.where, f"an expectation needs one of: {', '.join(KINDS)}{did_you_mean(first, KINDS)}")
    if len(kinds) > 1:
        raise FileError(item.key_at(kinds[1]), f"an expectation has one kind, not both {kinds[0]!r} and {kinds[1]!r}")
    kind = kinds[0]
    allowed = (kind, "name", *FIELDS[kind])
    for k in item:
        if k not in allowed:
            raise FileError(item.key_at(k), f"unknown field {k!r} for '{kind}'{did_you_mean(str(k), allowed)}; "
                            f"allowed: {', '.join(allowed)}")
    text = str(item.get("name") or _text(item, kind))
    at = item.key_at(kind)
    if kind in ("always", "never"):
        raw = item[kind]
        guard: Condition | None = None
        if isinstance(raw, str) and " while " in f" {raw} " and "while" not in item:
            main, _, cond_text = raw.partition(" while ")
            try:
                cond, guard = parse_condition(main, ctx), parse_condition(cond_text, ctx)
            except ExpressionError as exc:
                raise FileError(_at(item, kind), str(exc)) from None
        else:
            cond = _cond(item, kind, ctx)
            guard = _cond(item, "while", ctx) if "while" in item else None
        start = _seconds(item, "from") if "from" in item else None
        end = _seconds(item, "to") if "to" in item else None
        cls = Always if kind == "always" else Never
        return cls(text, at, index, cond, _Window(guard, start, end))
    if kind == "eventually":
        before = _seconds(item, "before") if "before" in item else None
        return Eventually(text, at, index, _cond(item, kind, ctx), before)
    if kind == "at":
        if "expect" not in item:
            raise FileError(item.where, "'at' needs 'expect': the condition that must hold then")
        return At(text, at, index, _seconds(item, "at"), _cond(item, "expect", ctx))
    if kind == "within":
        for needed, what in (("after", "the event, e.g. 'basketFull raised'"), ("expect", "the condition")):
            if needed not in item:
                raise FileError(item.where, f"'within' needs '{needed}': {what}")
        try:
            span = parse_span(item["within"])
        except ExpressionError as exc:
            raise FileError(_at(item, "within"), str(exc)) from None
        return Within(text, at, index, span, _cond(item, "after", ctx), _cond(item, "expect", ctx))
    return AtEnd(text, at, index, _cond(item, "at_end", ctx.ending()))


def _text(item: MarkedDict, kind: str) -> str:
    if kind == "within":
        return f"within {item['within']} after {item.get('after')}: {item.get('expect')}"
    if kind == "at":
        return f"at {item['at']}: {item.get('expect')}"
    parts = [f"{kind.replace('_', ' ')}: {item[kind]}"]
    for extra in ("while", "from", "to", "before"):
        if extra in item:
            parts.append(f"{extra} {item[extra]}")
    return " ".join(parts)


__all__ = ["KINDS", "METRICS", "Context", "Observation", "Expectation", "Broken", "Span", "parse_span",
           "parse_condition", "read_expectation", "ExpressionError"]
