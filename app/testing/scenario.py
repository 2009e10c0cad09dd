"""Scenario files (``*.scenario.yaml``): a tree, a world, a flag schedule, stand-ins, and what must happen.

::

    scenario: armBusy stops the motors within one tick   # what it tests (required)
    tree: ../trees/field_mission.yaml    # relative to this file (default: the field mission;
                                         # trees/mission.yaml for a capture)
    world:                               # a simulated field ...
      field: ../sim/fields/default.yaml  # (default: the packaged default field)
      seed: 0                            # sensor noise (default 0)
      rate: 100                          # ticks per simulated second (default 100)
    # world: {capture: run.capture.jsonl}  # ... or a capture to replay
    flags: [armBusy@5-6, basketFull@20]  # replaces the field's schedule ({flag, from, to} too)
    duration: 30 s                       # default: the field's duration, else 300 s; a capture: all of it
    initial: {field/state: END}          # blackboard values after the tree's own
    stand_ins:                           # nodes replaced by scripted leaves (standins.py)
      - type: HeadlandTurn
        returns: FAILURE
        writes: {turn/phase: END}
    expect:                              # expect.py
      - always: motors stopped while armBusy
      - within: 120 s
        after: basketFull raised
        expect: /go_home/phase == AT_HOME
      - at_end: collisions == 0
    slow: false                          # default: true when a simulation runs more than 60 s

Every problem is one ``file:line:col: message`` (:class:`FileError`),
before anything runs; the tree is built (and the stand-ins matched) when the
file is read, so a stand-in for a node the tree lacks is an error too.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rowpilot.app.errors import UsageError
from rowpilot.app.flag_schedule import flag_window
from rowpilot.app.testing.expect import Context, Expectation, ExpressionError, parse_span, read_expectation
from rowpilot.app.testing.standins import STATUSES, StandInSpec, substitute
from rowpilot.core import keys as keymod
from rowpilot.core.vocabulary import type_problem
from rowpilot.core.yamlfile import FileError, MarkedDict, MarkedList, Where, did_you_mean
from rowpilot.core.yamlfile import load as load_yaml
from rowpilot.sim.field import DEFAULT_FIELD, FlagWindow
from rowpilot.trees import FIELD_MISSION, MISSION, LoadedTree, load_tree

SUFFIX = ".scenario.yaml"
TOP = ("scenario", "tree", "world", "flags", "duration", "initial", "stand_ins", "expect", "slow")
WORLD = ("field", "seed", "rate", "capture")
STAND_IN = ("node", "type", "returns", "running_for", "writes")
#: A simulation longer than this is marked slow (pytest -m 'not slow' leaves it out).
SLOW_SECONDS = 60.0
DEFAULT_DURATION = 300.0
RUNNING = STATUSES["RUNNING"]


@dataclass
class Scenario:
    """A scenario file, read and checked."""

    path: Path
    name: str
    tree: Path
    field: Path | None  # a simulated world ...
    capture: Path | None  # ... or a replayed capture
    seed: int = 0
    rate: float = 100.0
    flags: tuple[FlagWindow, ...] | None = None  # None: the field's own schedule
    duration: float | None = None  # None: the field's, or the whole capture
    initial: dict[str, Any] = field(default_factory=dict)
    stand_ins: tuple[StandInSpec, ...] = ()
    expectations: tuple[Expectation, ...] = ()
    slow: bool = False
    where: Where = Where("", 1, 1)

    @property
    def simulated(self) -> bool:
        return self.capture is None


def _rel(base: Path, value: Any, where: Where, what: str) -> Path:
    if not isinstance(value, str) or not value:
        raise FileError(where, f"'{what}' is a file path, relative to the scenario file")
    path = Path(os.path.normpath(base / value)) if not Path(value).is_absolute() else Path(value)
    if not path.is_file():
        raise FileError(where, f"no such file: {value} (looked in {base})")
    return path


def _number(d: MarkedDict, name: str, default: float, lo: float, integer: bool = False) -> Any:
    if name not in d:
        return default
    v = d[name]
    problem = type_problem(v, int if integer else float)
    if problem:
        raise FileError(d.at(name), f"'{name}' {problem}")
    if v < lo or (not integer and not math.isfinite(v)):
        raise FileError(d.at(name), f"'{name}' must be {lo} or more, not {v}")
    return v if integer else float(v)


def _flags(items: Any, where: Where) -> tuple[FlagWindow, ...]:
    if not isinstance(items, MarkedList):
        raise FileError(where, "'flags' is a list: NAME@FROM[-TO] or {flag, from, to} items ([] for none)")
    out = []
    for i, item in enumerate(items):
        at = items.at(i)
        if isinstance(item, str):
            try:
                out.append(flag_window(item))
            except UsageError as exc:
                raise FileError(at, str(exc).replace("--flag ", "")) from None
            continue
        if not isinstance(item, MarkedDict):
            raise FileError(at, "a flag is NAME@FROM[-TO] or {flag: NAME, from: S, to: S}")
        for k in item:
            if k not in ("flag", "from", "to"):
                raise FileError(item.key_at(k), f"unknown field {k!r} of a flag; it has flag, from, to")
        spec = f"{item.get('flag')}@{item.get('from', 0)}" + (f"-{item['to']}" if "to" in item else "")
        try:
            out.append(flag_window(spec))
        except UsageError as exc:
            raise FileError(item.where, str(exc).replace(f"--flag {spec}: ", "")) from None
    return tuple(out)


class _Reader:
    def __init__(self, path: Path, data: MarkedDict) -> None:
        self.path = path
        self.base = path.parent
        self.data = data

    def scenario(self) -> tuple[Scenario, LoadedTree]:
        d = self.data
        for k in d:
            if k not in TOP:
                raise FileError(d.key_at(k), f"unknown top-level key {k!r}{did_you_mean(str(k), TOP)}; "
                                f"a scenario has {', '.join(TOP)}")
        name = d.get("scenario")
        if not isinstance(name, str) or not name.strip():
            raise FileError(d.at("scenario") if "scenario" in d else d.where,
                            "'scenario' names what the scenario tests (a line of text)")
        world = d.get("world", MarkedDict())
        if not isinstance(world, dict):
            raise FileError(d.at("world"), "'world' is {field: FILE, seed: N, rate: HZ} or {capture: FILE}")
        if not isinstance(world, MarkedDict):  # an empty mapping written {}
            world = MarkedDict()
            world.where, world.key_where, world.value_where = d.at("world"), {}, {}
        for k in world:
            if k not in WORLD:
                raise FileError(world.key_at(k), f"unknown field {k!r} of 'world'{did_you_mean(str(k), WORLD)}; "
                                f"it has {', '.join(WORLD)}")
        capture = field_path = None
        if "capture" in world:
            for k in ("field", "seed", "rate"):
                if k in world:
                    raise FileError(world.key_at(k), f"'{k}' is for a simulated field; this world replays a capture")
            capture = _rel(self.base, world["capture"], world.at("capture"), "capture")
        else:
            field_path = _rel(self.base, world["field"], world.at("field"), "field") if "field" in world else DEFAULT_FIELD
        seed = _number(world, "seed", 0, 0, integer=True)
        rate = _number(world, "rate", 100.0, 1e-9)
        tree_path = _rel(self.base, d["tree"], d.at("tree"), "tree") if "tree" in d else (
            MISSION if capture is not None else FIELD_MISSION)
        if capture is None:  # a simulated field: the mission's model on its robot's geometry (as rowpilot sim)
            from rowpilot.app.sessions.field_robot import robot_base
            from rowpilot.sim.field import load_field

            base = robot_base(load_field(field_path))
        else:  # a capture: the robot it records, as replay builds it
            from rowpilot.app.provenance import capture_base
            from rowpilot.core.capture import CaptureError

            try:
                base = capture_base(capture)
            except CaptureError as exc:
                raise FileError(world.at("capture"), f"the capture {capture}: {exc}") from None
        loaded = load_tree(tree_path, robot_base=base)
        flags = None
        if "flags" in d:
            if capture is not None:
                raise FileError(d.key_at("flags"), "'flags' schedules a simulated field's flags; a capture has its own")
            flags = _flags(d["flags"], d.at("flags"))
        duration = None
        if "duration" in d:
            try:
                span = parse_span(d["duration"])
            except ExpressionError as exc:
                raise FileError(d.at("duration"), str(exc)) from None
            if span.seconds is None or span.seconds <= 0:
                raise FileError(d.at("duration"), "'duration' is a time above 0 s")
            duration = span.seconds
        known = set(keymod.KEYS) | set(loaded.keys)
        values = {k: v.values for k, v in keymod.KEYS.items() if v.values}
        initial = self.initial(known, values)
        stand_ins = self.stand_ins(known, values)
        ctx = Context(frozenset(known), values, simulated=capture is None)
        expectations = self.expectations(ctx)
        slow = d.get("slow")
        if slow is not None and not isinstance(slow, bool):
            raise FileError(d.at("slow"), "'slow' is true or false")
        sc = Scenario(self.path, name.strip(), tree_path, field_path, capture, seed, rate, flags, duration,
                      initial, tuple(stand_ins), tuple(expectations), bool(slow), d.where)
        if slow is None:
            sc.slow = capture is None and self.sim_seconds(sc) > SLOW_SECONDS
        return sc, loaded

    def sim_seconds(self, sc: Scenario) -> float:
        if sc.duration is not None:
            return sc.duration
        from rowpilot.sim.field import load_field

        assert sc.field is not None
        return load_field(sc.field).duration or DEFAULT_DURATION

    def _key(self, name: Any, where: Where, known: set[str]) -> str:
        if not isinstance(name, str) or not name.strip("/"):
            raise FileError(where, f"a blackboard key is a non-empty string, not {name!r}")
        key = name if name.startswith("/") else "/" + name
        if key not in known:
            raise FileError(where, f"unknown blackboard key {key!r}{did_you_mean(key, known)}")
        return key

    def _values(self, mapping: Any, where: Where, what: str, known: set[str],
                values: dict[str, tuple[Any, ...]]) -> dict[str, Any]:
        if not isinstance(mapping, MarkedDict):
            raise FileError(where, f"'{what}' maps blackboard keys to values")
        out = {}
        for name, value in mapping.items():
            key = self._key(name, mapping.key_at(name), known)
            declared = keymod.KEYS.get(key)
            if declared is not None and declared.scalar is not None:
                problem = type_problem(value, declared.scalar)
                if problem:
                    raise FileError(mapping.at(name), f"{key} {problem}")
            allowed = values.get(key)
            if allowed and value not in allowed:
                guess = did_you_mean(str(value), [str(v) for v in allowed]) if isinstance(value, str) else ""
                raise FileError(mapping.at(name), f"{value!r} is not a value of {key} ({', '.join(map(str, allowed))}){guess}")
            out[key] = value
        return out

    def initial(self, known: set[str], values: dict[str, tuple[Any, ...]]) -> dict[str, Any]:
        if "initial" not in self.data:
            return {}
        return self._values(self.data["initial"], self.data.at("initial"), "initial", known, values)

    def stand_ins(self, known: set[str], values: dict[str, tuple[Any, ...]]) -> list[StandInSpec]:
        items = self.data.get("stand_ins")
        if items is None:
            return []
        if not isinstance(items, MarkedList):
            raise FileError(self.data.at("stand_ins"), "'stand_ins' is a list of {node or type, returns, ...}")
        out = []
        for i, item in enumerate(items):
            if not isinstance(item, MarkedDict):
                raise FileError(items.at(i), "a stand-in is a mapping: {node: NAME or PATH, returns: SUCCESS} "
                                "or {type: LEAF_TYPE, ...}")
            for k in item:
                if k not in STAND_IN:
                    raise FileError(item.key_at(k), f"unknown field {k!r} of a stand-in{did_you_mean(str(k), STAND_IN)}; "
                                    f"it has {', '.join(STAND_IN)}")
            chosen = [k for k in ("node", "type") if k in item]
            if len(chosen) != 1:
                raise FileError(item.where, "a stand-in names the nodes it replaces by 'node' (a name or a path) "
                                "or by 'type' (a leaf type), one of the two")
            by = chosen[0]
            pattern = item[by]
            if not isinstance(pattern, str) or not pattern:
                raise FileError(item.at(by), f"'{by}' is a name or a pattern (* and ? are wildcards)")
            if by == "node" and "/" in pattern:
                by = "path"
            returns = self._returns(item)
            running_for = None
            if "running_for" in item:
                try:
                    span = parse_span(item["running_for"])
                except ExpressionError as exc:
                    raise FileError(item.at("running_for"), str(exc)) from None
                if span.seconds is None:
                    raise FileError(item.at("running_for"), "'running_for' is a time in seconds (the bound clock)")
                if RUNNING in returns:
                    raise FileError(item.at("returns"), "with 'running_for' the stand-in runs first, then returns "
                                    "SUCCESS or FAILURE")
                running_for = span.seconds
            writes = self._values(item["writes"], item.at("writes"), "writes", known, values) if "writes" in item else {}
            out.append(StandInSpec(pattern, by, returns, running_for, writes, item.key_at(chosen[0])))
        return out

    def _returns(self, item: MarkedDict) -> tuple[Any, ...]:
        if "returns" not in item:
            return (STATUSES["SUCCESS"],)
        raw = item["returns"]
        seq = raw if isinstance(raw, list) else [raw]
        if not seq:
            raise FileError(item.at("returns"), "'returns' is a status or a non-empty list of statuses")
        out = []
        for i, s in enumerate(seq):
            if s not in STATUSES:
                where = raw.at(i) if isinstance(raw, MarkedList) else item.at("returns")
                guess = did_you_mean(str(s), list(STATUSES)) if isinstance(s, str) else ""
                raise FileError(where, f"a status is SUCCESS, FAILURE or RUNNING, not {s!r}{guess}")
            out.append(STATUSES[s])
        return tuple(out)

    def expectations(self, ctx: Context) -> list[Expectation]:
        items = self.data.get("expect")
        if not isinstance(items, MarkedList) or not items:
            raise FileError(self.data.at("expect") if "expect" in self.data else self.data.where,
                            "'expect' lists what must happen (a scenario that expects nothing tests nothing)")
        return [read_expectation(item, items.at(i), i, ctx) for i, item in enumerate(items)]


def load_scenario(path: str | Path) -> tuple[Scenario, LoadedTree]:
    """Read and check a scenario file; the scenario and its tree, built with the stand-ins in place.

    The stand-ins are matched here, so one for a node the tree lacks is an error of the file.
    """
    p = Path(path)
    data = load_yaml(p)
    sc, loaded = _Reader(p, data).scenario()
    if sc.stand_ins:
        loaded.root, _ = substitute(loaded.root, list(sc.stand_ins))
    loaded.initial.update(sc.initial)
    return sc, loaded


def find_scenarios(paths: list[Path]) -> list[Path]:
    """The scenario files named, and those under the folders named (sorted); UsageError for what is neither."""
    out: list[Path] = []
    for p in paths:
        if p.is_dir():
            out.extend(sorted(p.rglob(f"*{SUFFIX}")))
        elif p.is_file():
            out.append(p)
        else:
            raise UsageError(f"{p}: no such file or folder")
    seen: set[Path] = set()
    unique = []
    for p in out:
        if p.resolve() not in seen:
            seen.add(p.resolve())
            unique.append(p)
    return unique


__all__ = ["Scenario", "load_scenario", "find_scenarios", "SUFFIX", "SLOW_SECONDS"]
