"""Build a py_trees tree from a YAML tree file.

The format (README "Tree files" has a tour; ``rowpilot schema`` the JSON Schema)::

    tree: <node>                # the root
    subtrees: {Name: <node>}    # optional, used as {subtree: Name}
    initial: {key: value}       # optional blackboard values written before the first tick
    keys: {/my/key: "what"}     # optional keys of custom leaves, beyond rowpilot's own;
                                # {/my/state: {doc: "what", values: [A, B]}} for a state key,
                                # {/my/speed: {doc: "what", noisy: true}} for one that changes every tick
    robot: {length: 0.6, ...}   # optional, the mission's top file only: the robot model
                                # (trees/robot_file.py; or the name of a robot file)

A node is a mapping with one kind key:

- ``sequence`` / ``selector`` / ``parallel``: NAME, with ``children``;
  ``memory`` (default false) for sequence and selector; ``policy``
  (success_on_all, success_on_one, success_on_selected), ``synchronise`` and
  ``selected`` for parallel.
- a decorator (``inverter``, ``timeout``, ``retry``, ``repeat``, ...): NAME,
  with ``child`` and the decorator's own parameters.
- ``leaf``: TYPE (a registered name or ``package.module:Class``), with
  ``name``, ``remap`` (port -> key) and the leaf's parameters.
- ``subtree``: ``file.yaml`` (relative to this file) or a name from
  ``subtrees``, with ``name`` and ``remap`` (key -> key, applied to every
  key inside).
- ``switch``: NAME, with ``key``, ``cases: {VALUE: node or [nodes]}`` and
  ``default``; ``when`` / ``unless``: a condition node, with ``do`` and
  ``goto``; ``goto``: a case of the enclosing switch (trees/switch.py
  expands them to py_trees composites).

Every problem raises :class:`FileError` with ``file:line:col``; with
``collect`` (``rowpilot validate``) every problem of the files is raised at
once as :class:`FileErrors`. Values written to or compared with a state key
must be among its declared values (``keys.py``'s ``values``, or ``keys:``).
"""

from __future__ import annotations

import os
import re
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import py_trees

from rowpilot.core import keys as keymod
from rowpilot.behaviours.base import KeyName, Leaf
from rowpilot.behaviours.blackboard import OPERATORS
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel
from rowpilot.trees import decorators as clocked
from rowpilot.trees.mission_keys import MissionKeys, mission_keys
from rowpilot.trees.robot_file import apply_overrides, read_robot
from rowpilot.trees.registry import LeafImportError, LeafType, builtin_leaf_types, import_leaf_type
from rowpilot.trees.switch import CaseSpec, build_goto, build_switch, build_transition
from rowpilot.core.vocabulary import type_name, type_problem  # noqa: F401 - re-exported
from rowpilot.core.yamlfile import FileError, FileErrors, MarkedDict, MarkedList, Where, did_you_mean
from rowpilot.core.yamlfile import load as load_yaml

COMPOSITES = ("sequence", "selector", "parallel")
PARALLEL_POLICIES = ("success_on_all", "success_on_one", "success_on_selected")
ONE_SHOT_POLICIES = {
    "on_completion": py_trees.common.OneShotPolicy.ON_COMPLETION,
    "on_successful_completion": py_trees.common.OneShotPolicy.ON_SUCCESSFUL_COMPLETION,
}


@dataclass(frozen=True)
class DecoratorSpec:
    cls: type
    params: dict[str, Any]  # parameter -> annotation
    doc: str


_D = py_trees.decorators
DECORATORS: dict[str, DecoratorSpec] = {
    "inverter": DecoratorSpec(_D.Inverter, {}, "SUCCESS <-> FAILURE"),
    "timeout": DecoratorSpec(clocked.Timeout, {"duration": float},
                             "FAILURE if the child runs longer than duration s of the bound clock"),
    "retry": DecoratorSpec(_D.Retry, {"attempts": int}, "re-run a failing child up to attempts times"),
    "repeat": DecoratorSpec(_D.Repeat, {"count": int}, "run a succeeding child count times"),
    "one_shot": DecoratorSpec(_D.OneShot, {"policy": Literal["on_completion", "on_successful_completion"]}, "run once"),
    "eternal_guard": DecoratorSpec(_D.EternalGuard, {"condition": dict}, "re-check condition {key, op, value} every tick"),
    "status_to_blackboard": DecoratorSpec(_D.StatusToBlackboard, {"key": KeyName}, "write the child's status"),
    "count": DecoratorSpec(_D.Count, {}, "count the child's statuses"),
    "pass_through": DecoratorSpec(_D.PassThrough, {}, "the child's status unchanged"),
    "success_is_failure": DecoratorSpec(_D.SuccessIsFailure, {}, "SUCCESS -> FAILURE"),
    "success_is_running": DecoratorSpec(_D.SuccessIsRunning, {}, "SUCCESS -> RUNNING"),
    "failure_is_success": DecoratorSpec(_D.FailureIsSuccess, {}, "FAILURE -> SUCCESS"),
    "failure_is_running": DecoratorSpec(_D.FailureIsRunning, {}, "FAILURE -> RUNNING"),
    "running_is_failure": DecoratorSpec(_D.RunningIsFailure, {}, "RUNNING -> FAILURE"),
    "running_is_success": DecoratorSpec(_D.RunningIsSuccess, {}, "RUNNING -> SUCCESS"),
}
TRANSITIONS = ("when", "unless")
KINDS = COMPOSITES + ("switch",) + TRANSITIONS + ("goto",) + tuple(DECORATORS) + ("leaf", "subtree")
TOP_LEVEL = ("tree", "subtrees", "initial", "keys", "robot")
#: Includes nested deeper than this are refused (a chain of files, not a tree, would exhaust the stack).
MAX_INCLUDE_DEPTH = 32
#: The largest tree file loaded (or hot-reloaded), in bytes: the shipped ones are under 5 KB. A bigger file
#: is refused unread, one ``file:1:1`` line.
MAX_TREE_BYTES = 1 << 20


@dataclass(frozen=True)
class LeafOrigin:
    """What a leaf was built from, as written in its file (keys before any subtree remap).

    Attached to each built leaf as ``rowpilot_leaf`` so exporters and displays
    can show the tree as its author wrote it.
    """

    type: str  # the leaf type as written: a registered name or package.module:Class
    leaf_type: LeafType
    params: dict[str, Any]  # the parameters the file gives (defaults left out)
    ports: dict[str, str]  # port -> key, in the file's own namespace


@dataclass(frozen=True)
class SubtreeOrigin:
    """A subtree include, attached to the subtree's root node (``rowpilot_subtrees``, innermost first)."""

    id: str  # the file's stem, or the name under ``subtrees:``
    source: str  # the file that defines it, as displayed in errors
    remap: dict[str, str]  # key inside -> key outside, as written on the include


@dataclass(frozen=True)
class NodeDetails:
    """What a tree file gave one node: its type, its parameters (defaults filled in), its ports' keys."""

    type: str
    params: dict[str, Any]
    ports: dict[str, str]
    where: Where
    access: dict[str, str] = field(default_factory=dict)  # port -> "read" / "write"


@dataclass
class LoadedTree:
    """A built tree: its root, the initial blackboard values, the files it came from."""

    root: py_trees.behaviour.Behaviour
    initial: dict[str, Any]
    files: list[Path]
    keys: dict[str, str] = field(default_factory=dict)  # extra keys declared by the files
    warnings: list[FileError] = field(default_factory=list)  # file:line:col lines that do not stop the tree
    details: dict[Any, "NodeDetails"] = field(default_factory=dict)  # node id -> its type, parameters, ports
    key_values: dict[str, tuple[Any, ...]] = field(default_factory=dict)  # declared state keys of ``keys`` -> values
    robot: RobotModel = DEFAULT_ROBOT  # the mission's model of the robot, as its leaves were given it
    noisy: frozenset[str] = frozenset()  # keys: the keys the files declared noisy
    # Initial values set from outside the files (a sweep's ``initial:`` override): what the simulator tells
    # a tree of its field (app/sessions/sim.py's tell_home, tell_headland) never overwrites them.
    pinned: frozenset[str] = frozenset()
    # The dotted fields of the model set before the tree's own robot: (the simulated robot's geometry,
    # app/sessions/field_robot.py): a reload or a replay builds the tree on the same.
    robot_base: dict[str, Any] = field(default_factory=dict)
    _keys: MissionKeys | None = field(default=None, repr=False, compare=False)

    def mission_keys(self) -> MissionKeys:
        """The mission's state keys, the keys it uses and the noisy ones (trees/mission_keys.py), worked out once."""
        if self._keys is None:
            self._keys = mission_keys(self.root, self.initial, self.key_values, self.noisy)
        return self._keys

    def behaviour_tree(self) -> py_trees.trees.BehaviourTree:
        return py_trees.trees.BehaviourTree(self.root)


def normalise_key(key: str) -> str:
    return key if key.startswith("/") else "/" + key


class _File:
    """One tree file being built: its path, its named subtrees, the include stack."""

    def __init__(self, path: Path, display: str, data: MarkedDict, stack: tuple[Path, ...]) -> None:
        self.path = path
        self.display = display
        self.data = data
        self.stack = stack


@dataclass(frozen=True)
class _Switch:
    """An enclosing ``switch`` while its cases are built: where ``goto`` writes, and what it may write."""

    key: str
    cases: tuple[Any, ...]
    allowed: tuple[Any, ...] | None  # the values goto may name: the cases, or every declared value with a default
    local_key: str = ""  # the key as the file writes it (before subtree remaps), for exporters


class Builder:
    """Builds one tree file (and its includes); with ``collect`` it gathers every error instead of the first."""

    def __init__(self, leaf_types: dict[str, LeafType] | None = None, collect: bool = False,
                 robot_overrides: tuple[dict[str, Any], Where] | None = None,
                 robot_base: tuple[dict[str, Any], Where] | None = None) -> None:
        # The model the tree's robot: (and a sweep's overrides) change: the original tank's, with what the
        # world the tree is bound to says of the robot first (robot_base: the field file's geometry).
        self.robot_base = dict(robot_base[0]) if robot_base is not None else {}
        self.robot = DEFAULT_ROBOT if robot_base is None else apply_overrides(DEFAULT_ROBOT, *robot_base)
        self.robot_overrides = robot_overrides  # dotted field -> value, and where they were asked (a sweep)
        self.leaf_types = leaf_types if leaf_types is not None else builtin_leaf_types()
        self.known_keys: dict[str, str] = {k: v.doc for k, v in keymod.KEYS.items()}
        self.key_values: dict[str, tuple[Any, ...]] = {k: v.values for k, v in keymod.KEYS.items() if v.values}
        self.initial: dict[str, Any] = {}
        self.files: list[Path] = []
        self.extra_keys: dict[str, str] = {}
        self.noisy: set[str] = set()
        self._named_stack: list[tuple[str, str]] = []
        self._switches: list[_Switch] = []
        self.collect = collect
        self.errors: list[FileError] = []
        self.warnings: list[FileError] = []
        self.details: dict[Any, NodeDetails] = {}  # node id -> what the file gave it (``show --params``)

    # -- files -----------------------------------------------------------
    def load(self, path: str | Path) -> LoadedTree:
        try:
            root = self._build_file(Path(path), str(path), (), {}, where=None)
        except FileError as exc:
            self.errors.append(exc)
        except RecursionError:  # a last guard: the YAML depth and include limits should stop it first
            self.errors.append(FileError(Where(str(path), 1, 1), "the tree nests too deeply to build"))
        if self.errors:
            raise self.errors[0] if len(self.errors) == 1 else FileErrors(_unique(self.errors))
        values = {k: self.key_values[k] for k in self.extra_keys if k in self.key_values}
        return LoadedTree(root, self.initial, self.files, self.extra_keys, _unique(self.warnings), self.details, values,
                          self.robot, frozenset(self.noisy), robot_base=self.robot_base)

    def _fail(self, exc: FileError) -> None:
        """Record an error and go on (collect mode), or raise it."""
        if not self.collect:
            raise exc
        if isinstance(exc, FileErrors):
            self.errors.extend(exc.errors)
        else:
            self.errors.append(exc)

    def warn(self, where: Where, message: str) -> None:
        self.warnings.append(FileError(where, f"warning: {message}"))

    def _build_file(
        self, path: Path, display: str, stack: tuple[Path, ...], remap: dict[str, str], where: Where | None
    ) -> py_trees.behaviour.Behaviour:
        resolved = path.resolve()
        if resolved in stack:
            chain = " -> ".join(p.name for p in (*stack, resolved))
            raise FileError(where or Where(display, 1, 1), f"include cycle: {chain}")
        if where is not None and not resolved.is_file():
            raise FileError(where, f"no such tree file: {display}")
        if len(stack) >= MAX_INCLUDE_DEPTH:
            raise FileError(where or Where(display, 1, 1), f"includes nested more than {MAX_INCLUDE_DEPTH} files deep")
        if where is None:
            data = load_yaml(path, display, MAX_TREE_BYTES, "a tree file")
        else:
            # An included file that is not a tree file is named, never quoted: it may be any file.
            try:
                data = load_yaml(path, display, MAX_TREE_BYTES, "a tree file")
            except FileError as exc:
                if exc.message.startswith(("YAML", "the file must", "cannot read")) and not _looks_like_tree(resolved):
                    raise FileError(where, f"{display} is not a tree file (it is not a YAML mapping with 'tree:')") from None
                raise
            if "tree" not in data:
                raise FileError(where, f"{display} is not a tree file (it has no top-level 'tree:')")
        f = _File(resolved, display, data, (*stack, resolved))
        self.files.append(resolved)
        for key in data:
            if key not in TOP_LEVEL:
                self._fail(FileError(data.key_at(key), f"unknown top-level key {key!r}{did_you_mean(str(key), TOP_LEVEL)}"
                                     f"; a tree file has {', '.join(TOP_LEVEL)}"))
        if "tree" not in data:
            raise FileError(data.where, "missing 'tree': the root node of this file")
        self._declare_keys(f)
        self._read_robot(f)
        self._read_initial(f, remap)
        subtrees = data.get("subtrees", MarkedDict())
        if not isinstance(subtrees, dict):
            raise FileError(data.at("subtrees"), "'subtrees' must map names to nodes")
        return self._node(f, data["tree"], data.at("tree"), remap)

    def _declare_keys(self, f: _File) -> None:
        declared = f.data.get("keys")
        if declared is None:
            return
        if not isinstance(declared, dict):
            self._fail(FileError(f.data.at("keys"), "'keys' must map key names to descriptions"))
            return
        for name, doc in declared.items():
            try:  # each declaration on its own, as _read_initial does
                self._declare_key(declared, name, doc)
            except FileError as exc:
                self._fail(exc)

    def _declare_key(self, declared: MarkedDict, name: Any, doc: Any) -> None:
        if not isinstance(name, str) or not name.strip("/"):
            raise FileError(declared.key_at(name), "a key name is a non-empty string")
        key = normalise_key(name)
        if isinstance(doc, MarkedDict):  # {doc: "...", values: [A, B], noisy: true}: a state key, a noisy one
            self._check_fields(doc, ("doc", "values", "noisy"), f"key {key}")
            noisy = doc.get("noisy", False)
            if not isinstance(noisy, bool):
                raise FileError(doc.at("noisy"), "'noisy' is true or false: whether the key changes nearly every tick")
            if noisy:
                self.noisy.add(key)
            values = doc.get("values")
            if values is not None:
                if not isinstance(values, list) or not values:
                    raise FileError(doc.at("values"), "'values' is a non-empty list of strings or integers")
                if not all(isinstance(v, (str, int)) and not isinstance(v, bool) for v in values):
                    raise FileError(doc.at("values"), "'values' are strings or integers; ON, OFF, yes and no "
                                    "are YAML booleans: quote them")
                self.key_values[key] = tuple(values)
            doc = doc.get("doc", "")
        self.known_keys[key] = str(doc)
        self.extra_keys[key] = str(doc)

    def _read_robot(self, f: _File) -> None:
        """The mission's robot model, from its top file; an included file uses it and declares none."""
        top = len(f.stack) == 1
        if "robot" in f.data:
            if not top:
                raise FileError(f.data.key_at("robot"), "'robot:' is the mission's: declare it in the top tree file "
                                "(an included tree uses the robot of the tree that includes it)")
            self.robot = read_robot(f.data["robot"], f.data.at("robot"), f.path, f.display, base=self.robot)
        if top and self.robot_overrides is not None:
            self.robot = apply_overrides(self.robot, *self.robot_overrides)

    def _read_initial(self, f: _File, remap: dict[str, str]) -> None:
        initial = f.data.get("initial")
        if initial is None:
            return
        if not isinstance(initial, dict):
            self._fail(FileError(f.data.at("initial"), "'initial' must map keys to values"))
            return
        for name, value in initial.items():
            try:  # each entry on its own: collect mode reports every bad one, and the tree's errors after them
                key = self._key(name, initial.key_at(name), remap)
                declared = keymod.KEYS.get(key)
                if declared is not None and declared.scalar is not None:
                    problem = type_problem(value, declared.scalar)
                    if problem:
                        raise FileError(initial.at(name), f"initial value of {key} {problem}")
                self.check_value(key, value, initial.at(name), "initial value")
            except FileError as exc:
                self._fail(exc)
                continue
            self.initial[key] = value

    # -- keys ------------------------------------------------------------
    def check_value(self, key: str, value: Any, where: Where, what: str, allowed: tuple[Any, ...] | None = None) -> None:
        """A value written to (or compared with) a state key must be one of its declared values."""
        values = allowed if allowed is not None else self.key_values.get(key)
        if values is None or value in values:
            return
        guess = did_you_mean(str(value), [str(v) for v in values]) if isinstance(value, str) else ""
        listed = ", ".join(str(v) for v in values)
        raise FileError(where, f"{what} {value!r} is not a value of {key} ({listed}){guess}")

    def _key(self, name: Any, where: Where, remap: dict[str, str]) -> str:
        if not isinstance(name, str) or not name.strip("/"):
            raise FileError(where, f"a blackboard key is a non-empty string, not {name!r}")
        key = normalise_key(name)
        key = remap.get(key, key)
        if key not in self.known_keys:
            raise FileError(where, f"unknown blackboard key {key!r}{did_you_mean(key, set(self.known_keys))}; "
                            "declare keys of custom leaves under 'keys:'")
        return key

    def _subtree_remap(self, spec: MarkedDict, remap: dict[str, str]) -> dict[str, str]:
        own = spec.get("remap")
        if own is None:
            return remap
        if not isinstance(own, dict):
            raise FileError(spec.at("remap"), "'remap' on a subtree maps keys to keys")
        inner: dict[str, str] = {}
        for src, dst in own.items():
            if not isinstance(src, str):
                raise FileError(own.key_at(src), "a remapped key is a string")
            inner[normalise_key(src)] = self._key(dst, own.at(src), remap)
        # Keys the subtree does not remap still go through the outer remap.
        merged = dict(remap)
        merged.update(inner)
        return merged

    # -- nodes -----------------------------------------------------------
    def _node(self, f: _File, spec: Any, where: Where, remap: dict[str, str]) -> py_trees.behaviour.Behaviour:
        try:
            return self._build_node(f, spec, where, remap)
        except FileError as exc:
            self._fail(exc)  # collect mode: record it, stand a placeholder in, build the siblings
            return py_trees.behaviours.Dummy(name="(error)")

    def _build_node(self, f: _File, spec: Any, where: Where, remap: dict[str, str]) -> py_trees.behaviour.Behaviour:
        if not isinstance(spec, MarkedDict):
            raise FileError(where, f"a node is a mapping with one of: {', '.join(KINDS)}")
        kinds = [k for k in spec if k in KINDS]
        if "goto" in kinds and any(k in TRANSITIONS for k in kinds):
            kinds.remove("goto")  # when/unless take goto as a field
        if not kinds:
            guess = did_you_mean(str(next(iter(spec), "")), KINDS)
            raise FileError(spec.where, f"a node needs one of: {', '.join(KINDS)}{guess}")
        if len(kinds) > 1:
            raise FileError(spec.key_at(kinds[1]), f"a node has one kind, not both {kinds[0]!r} and {kinds[1]!r}")
        kind = kinds[0]
        if kind in COMPOSITES:
            return self._composite(f, kind, spec, remap)
        if kind in DECORATORS:
            return self._decorator(f, kind, spec, remap)
        if kind == "leaf":
            return self._leaf(f, spec, remap)
        if kind == "switch":
            return self._switch(f, spec, remap)
        if kind in TRANSITIONS:
            return self._transition(f, kind, spec, remap)
        if kind == "goto":
            return self._goto(f, spec, remap)
        return self._subtree(f, spec, remap)

    # -- state machines --------------------------------------------------
    def _switch(self, f: _File, spec: MarkedDict, remap: dict[str, str]) -> py_trees.behaviour.Behaviour:
        self._check_fields(spec, ("switch", "key", "cases", "default"), "a switch")
        name = self._name(spec, "switch", "Switch")
        if "key" not in spec:
            raise FileError(spec.where, "a switch needs 'key': the blackboard key whose value picks the case")
        key = self._key(spec["key"], spec.at("key"), remap)
        cases = spec.get("cases")
        if not isinstance(cases, MarkedDict) or not cases:
            raise FileError(spec.at("cases"), "'cases' maps each value of the key to a node (or a list of nodes)")
        declared = self.key_values.get(key)
        for value in cases:
            if not isinstance(value, (str, int)) or isinstance(value, bool):
                raise FileError(cases.key_at(value), f"a case is a value of {key}: a string or an integer")
            self.check_value(key, value, cases.key_at(value), "case")
        has_default = "default" in spec
        if declared and not has_default:
            missing = [v for v in declared if v not in cases]
            if missing:
                self.warn(spec.where, f"switch {name!r} has no case for {', '.join(map(str, missing))} and no "
                          "default: it fails (and its parent moves on) while the key holds that value")
        # goto may name a case; with a default, any declared value (any value at all if none are declared).
        allowed = (declared or None) if has_default else tuple(cases)
        local_key = normalise_key(str(spec["key"]))
        self._switches.append(_Switch(key, tuple(cases), allowed, local_key))
        try:
            built = [CaseSpec(value, self._body(f, cases[value], cases.at(value), remap)) for value in cases]
            default = self._body(f, spec["default"], spec.at("default"), remap) if has_default else None
        finally:
            self._switches.pop()
        node = build_switch(name, key, built, default)
        node.rowpilot_switch_key = key  # displays show the state of every switch (trees/mission_keys.py)
        for case, sequence in zip(built, node.children):  # the guards are Check leaves, as if written so
            self._origin(sequence.children[0], "Check", {"key": local_key, "value": case.value})
        self.details[node.id] = NodeDetails("switch", {"key": key}, {}, spec.where)
        return node

    def _origin(self, node: py_trees.behaviour.Behaviour, type_: str, params: dict[str, Any]) -> None:
        """Mark a leaf the loader generated with what it would have been written as (for exporters)."""
        node.rowpilot_leaf = LeafOrigin(type_, self.leaf_types[type_], params, {})

    def _body(self, f: _File, spec: Any, where: Where, remap: dict[str, str]) -> list[py_trees.behaviour.Behaviour]:
        """A case: one node, or a list of nodes run in order (a sequence named after the case)."""
        if isinstance(spec, MarkedList):
            if not spec:
                raise FileError(where, "a case's list of nodes is empty")
            return [self._node(f, c, spec.at(i), remap) for i, c in enumerate(spec)]
        return [self._node(f, spec, where, remap)]

    def _target(self, spec: MarkedDict) -> tuple[_Switch, Any]:
        if not self._switches:
            raise FileError(spec.key_at("goto"), "'goto' changes the state of an enclosing switch, and there is "
                            "none here; write a Set leaf to set a key")
        sw = self._switches[-1]
        value = spec["goto"]
        self.check_value(sw.key, value, spec.at("goto"), "goto", sw.allowed)
        return sw, value

    def _goto(self, f: _File, spec: MarkedDict, remap: dict[str, str]) -> py_trees.behaviour.Behaviour:
        self._check_fields(spec, ("goto", "name"), "a goto")
        sw, value = self._target(spec)
        node = build_goto(sw.key, value, self._name(spec, "name", ""))
        self._origin(node, "Set", {"key": sw.local_key, "value": value})
        return node

    def _transition(self, f: _File, kind: str, spec: MarkedDict, remap: dict[str, str]) -> py_trees.behaviour.Behaviour:
        self._check_fields(spec, (kind, "do", "goto", "name"), f"a {kind!r} transition")
        if "do" not in spec and "goto" not in spec:
            raise FileError(spec.where, f"a {kind!r} transition needs 'goto: STATE', 'do: [nodes]', or both")
        condition = self._node(f, spec[kind], spec.at(kind), remap)
        actions = self._body(f, spec["do"], spec.at("do"), remap) if "do" in spec else []
        goto = None
        if "goto" in spec:
            sw, value = self._target(spec)
            goto = (sw.key, value)
        node = build_transition(self._name(spec, "name", ""), kind == "when", condition, actions, goto)
        if goto is not None:
            last = node.children[1]
            setter = last.children[-1] if isinstance(last, py_trees.composites.Composite) else last
            self._origin(setter, "Set", {"key": sw.local_key, "value": goto[1]})
        return node

    def _check_fields(self, spec: MarkedDict, allowed: tuple[str, ...], what: str) -> None:
        for key in spec:
            if key not in allowed:
                raise FileError(spec.key_at(key), f"unknown field {key!r} for {what}{did_you_mean(str(key), allowed)}"
                                f"; allowed: {', '.join(allowed)}")

    def _name(self, spec: MarkedDict, kind: str, default: str) -> str:
        value = spec.get(kind)
        if value is None:
            return default
        if not isinstance(value, str):
            raise FileError(spec.at(kind), f"the {kind}'s name is a string")
        return value

    def _children(self, f: _File, spec: MarkedDict, remap: dict[str, str]) -> list[py_trees.behaviour.Behaviour]:
        children = spec.get("children")
        if not isinstance(children, MarkedList) or not children:
            raise FileError(spec.at("children"), "'children' must be a non-empty list of nodes")

        return [self._node(f, c, children.at(i), remap) for i, c in enumerate(children)]

    def _composite(self, f: _File, kind: str, spec: MarkedDict, remap: dict[str, str]) -> py_trees.behaviour.Behaviour:
        name = self._name(spec, kind, kind.capitalize())
        if kind == "parallel":
            self._check_fields(spec, (kind, "children", "policy", "synchronise", "selected"), "a parallel")
            policy = self._typed(spec, "policy", Literal[PARALLEL_POLICIES], "success_on_all")  # type: ignore[valid-type]
            sync = self._typed(spec, "synchronise", bool, True)
            children = self._children(f, spec, remap)
            if policy == "success_on_all":
                pol: py_trees.common.ParallelPolicy.Base = py_trees.common.ParallelPolicy.SuccessOnAll(synchronise=sync)
            elif policy == "success_on_one":
                pol = py_trees.common.ParallelPolicy.SuccessOnOne()
            else:
                selected_names = self._typed(spec, "selected", list[str], None)
                if not selected_names:
                    raise FileError(spec.at("selected"), "success_on_selected needs 'selected': child names")
                by_name = {c.name: c for c in children}
                for i, n in enumerate(selected_names):
                    if n not in by_name:
                        raise FileError(spec["selected"].at(i), f"no child named {n!r}{did_you_mean(n, set(by_name))}")
                pol = py_trees.common.ParallelPolicy.SuccessOnSelected(
                    children=[by_name[n] for n in selected_names], synchronise=sync
                )
            return py_trees.composites.Parallel(name=name, policy=pol, children=children)
        self._check_fields(spec, (kind, "children", "memory"), f"a {kind}")
        memory = self._typed(spec, "memory", bool, False)
        cls = py_trees.composites.Sequence if kind == "sequence" else py_trees.composites.Selector
        return cls(name=name, memory=memory, children=self._children(f, spec, remap))

    def _decorator(self, f: _File, kind: str, spec: MarkedDict, remap: dict[str, str]) -> py_trees.behaviour.Behaviour:
        d = DECORATORS[kind]
        self._check_fields(spec, (kind, "child", *d.params), f"a {kind} decorator")
        if "child" not in spec:
            raise FileError(spec.where, f"a {kind} decorator needs 'child': one node")
        name = self._name(spec, kind, kind.replace("_", " ").capitalize())
        child = self._node(f, spec["child"], spec.at("child"), remap)
        kwargs: dict[str, Any] = {}
        for param, annotation in d.params.items():
            if param == "condition":
                continue
            if param not in spec:
                raise FileError(spec.where, f"a {kind} decorator needs {param!r}")
            kwargs[param] = self._typed(spec, param, annotation, None)
            if param in ("duration", "attempts", "count") and kwargs[param] <= 0:
                raise FileError(spec.at(param), f"{param!r} must be more than 0, not {kwargs[param]}")
        node = self._make_decorator(kind, d, spec, name, child, kwargs, remap)
        shown = dict(kwargs)
        if kind == "eternal_guard":
            shown = {"condition": dict(spec.get("condition") or {})}
        self.details[node.id] = NodeDetails(kind, shown, {}, spec.where)
        return node

    def _make_decorator(self, kind: str, d: DecoratorSpec, spec: MarkedDict, name: str,
                        child: py_trees.behaviour.Behaviour, kwargs: dict[str, Any],
                        remap: dict[str, str]) -> py_trees.behaviour.Behaviour:
        if kind == "timeout":
            if not clocked.may_run(child):
                self.warn(spec.where, f"timeout {name!r} can never fire: its child never returns RUNNING")
            return d.cls(name=name, child=child, duration=kwargs["duration"])
        if issubclass(d.cls, clocked.CONVERTS_RUNNING):
            for inner in clocked.needs_running(child):
                self.warn(spec.where, f"{kind} {name!r} stops {inner.name!r} every tick it is RUNNING "
                          f"({_why_running(inner)}): it starts again at the next tick and never works; "
                          "a parallel (synchronise: false) keeps a running branch running while later ones tick")
        if kind == "retry":
            return d.cls(name=name, child=child, num_failures=kwargs["attempts"])
        if kind == "repeat":
            return d.cls(name=name, child=child, num_success=kwargs["count"])
        if kind == "one_shot":
            return d.cls(name=name, child=child, policy=ONE_SHOT_POLICIES[kwargs["policy"]])
        if kind == "status_to_blackboard":
            key = self._key(kwargs["key"], spec.at("key"), remap)
            return d.cls(name=name, child=child, variable_name=key)
        if kind == "eternal_guard":
            return self._eternal_guard(spec, name, child, remap)
        return d.cls(name=name, child=child)

    def _eternal_guard(
        self, spec: MarkedDict, name: str, child: py_trees.behaviour.Behaviour, remap: dict[str, str]
    ) -> py_trees.behaviour.Behaviour:
        cond = spec.get("condition")
        if not isinstance(cond, MarkedDict):
            raise FileError(spec.at("condition"), "'condition' is a mapping {key, op, value}")
        self._check_fields(cond, ("key", "op", "value"), "a condition")
        if "key" not in cond or "value" not in cond:
            raise FileError(cond.where, "a condition needs 'key' and 'value' (and 'op', default ==)")
        key = self._key(cond["key"], cond.at("key"), remap)
        op_name = self._typed(cond, "op", Literal[tuple(OPERATORS)], "==")  # type: ignore[valid-type]
        op = OPERATORS[op_name]
        value = cond["value"]
        if op_name in ("==", "!="):
            self.check_value(key, value, cond.at("value"), "compared value")

        def condition(blackboard: py_trees.blackboard.Client) -> bool:
            return blackboard.exists(key) and bool(op(blackboard.get(key), value))

        return py_trees.decorators.EternalGuard(name=name, child=child, condition=condition, blackboard_keys=[key])

    def _leaf(self, f: _File, spec: MarkedDict, remap: dict[str, str]) -> py_trees.behaviour.Behaviour:
        type_name = spec["leaf"]
        if not isinstance(type_name, str):
            raise FileError(spec.at("leaf"), "'leaf' names a leaf type")
        lt = self.leaf_types.get(type_name)
        if lt is None and ":" in type_name:
            try:
                # Resolved against the tree file's folder and the current folder, then the installed packages.
                lt = import_leaf_type(type_name, search=(str(Path(f.path).parent), os.getcwd()))
            except LeafImportError as exc:
                raise FileError(spec.at("leaf"), str(exc)) from None
            self.leaf_types[type_name] = lt
        if lt is None:
            raise FileError(spec.at("leaf"), f"unknown leaf type {type_name!r}{did_you_mean(type_name, set(self.leaf_types))}"
                            "; a custom leaf is named by import path, package.module:Class")
        allowed = ("leaf", "name", "remap", *lt.params)
        self._check_fields(spec, allowed, f"leaf {type_name}")
        kwargs: dict[str, Any] = {}
        for pname, param in lt.params.items():
            if pname not in spec:
                if param.required:
                    raise FileError(spec.where, f"leaf {type_name} needs parameter {pname!r}")
                default = param.default
                if is_key_type(param.annotation) and default not in (None, ""):
                    default = self._resolve_key_value(default, param.annotation, spec.where, remap)
                kwargs[pname] = default
                continue
            value = self._typed(spec, pname, param.annotation, None)
            if is_key_type(param.annotation):
                value = self._resolve_key_value(value, param.annotation, spec.at(pname), remap, spec.get(pname))
            kwargs[pname] = value
        name = spec.get("name")
        if name is not None and not isinstance(name, str):
            raise FileError(spec.at("name"), "a leaf's name is a string")
        port_remap = self._port_remap(spec, lt, remap)
        self._check_written_values(spec, lt, kwargs, port_remap)
        if lt.takes_robot:
            kwargs["robot"] = self.robot
        if name is not None:
            kwargs["name"] = name
        elif lt.name_param == "required":
            kwargs["name"] = type_name.rpartition(":")[2]
        try:
            node = lt.factory(**kwargs)
        except (ValueError, TypeError) as exc:
            raise FileError(spec.where, f"leaf {type_name}: {exc}") from None
        except Exception as exc:  # noqa: BLE001 - a custom leaf's bug still gets file:line:col
            raise FileError(spec.where, f"leaf {type_name} failed to build: {type(exc).__name__}: {exc}") from None
        if not isinstance(node, py_trees.behaviour.Behaviour):
            raise FileError(spec.at("leaf"), f"{type_name} did not make a py_trees Behaviour")
        own_remap = spec.get("remap") or {}
        local_ports = {p: normalise_key(str(own_remap.get(p, d))) for p, d in lt.ports.items() if own_remap.get(p, d)}
        node.rowpilot_leaf = LeafOrigin(type_name, lt, {p: spec[p] for p in lt.params if p in spec}, local_ports)
        try:
            if isinstance(node, Leaf):
                node.wire(port_remap)
            elif hasattr(node, "setup_ports"):
                node.setup_ports(port_remap)
        except Exception as exc:  # noqa: BLE001 - likewise for a custom leaf's ports
            raise FileError(spec.where, f"leaf {type_name}: its ports: {type(exc).__name__}: {exc}") from None
        params = {k: v for k, v in kwargs.items() if k not in ("name", "robot")}
        self.details[node.id] = NodeDetails(type_name, params, port_remap, spec.where, lt.port_access)
        return node

    def _check_written_values(self, spec: MarkedDict, lt: LeafType, kwargs: dict[str, Any], ports: dict[str, str]) -> None:
        """A parameter the leaf writes to a state key (Set's value, ...) must be one of the key's values."""
        checks = [(p, t, "value") for p, t in lt.value_writes.items()]
        if kwargs.get("op", "==") in ("==", "!="):
            checks += [(p, t, "compared value") for p, t in lt.value_compares.items()]
        for param, target, what in checks:
            key = ports.get(target) if target in lt.ports else kwargs.get(target)
            if isinstance(key, str) and param in kwargs:
                self.check_value(key, kwargs[param], spec.at(param) if param in spec else spec.where, what)

    def _port_remap(self, spec: MarkedDict, lt: LeafType, remap: dict[str, str]) -> dict[str, str]:
        own = spec.get("remap", MarkedDict())
        if not isinstance(own, dict):
            raise FileError(spec.at("remap"), "'remap' on a leaf maps its ports to keys")
        for port in own:
            if port not in lt.ports:
                ports = ", ".join(sorted(lt.ports)) or "none"
                raise FileError(own.key_at(port), f"leaf {lt.name} has no port {port!r}"
                                f"{did_you_mean(str(port), set(lt.ports))}; its ports: {ports}")
        out = {}
        for port, default_key in lt.ports.items():
            if port in own:
                out[port] = self._key(own[port], own.at(port), remap)
            elif default_key:
                out[port] = self._key(default_key, spec.where, remap)
        return out

    def _resolve_key_value(self, value: Any, annotation: Any, where: Where, remap: dict[str, str], raw: Any = None) -> Any:
        if isinstance(value, list):
            items = value
            wheres = [raw.at(i) if isinstance(raw, MarkedList) else where for i in range(len(items))]
            return [self._key(v, w, remap) for v, w in zip(items, wheres)]
        return self._key(value, where, remap)

    def _subtree(self, f: _File, spec: MarkedDict, remap: dict[str, str]) -> py_trees.behaviour.Behaviour:
        self._check_fields(spec, ("subtree", "name", "remap"), "a subtree")
        target = spec["subtree"]
        if not isinstance(target, str) or not target:
            raise FileError(spec.at("subtree"), "'subtree' names a file (x.yaml) or a subtree of this file")
        inner = self._subtree_remap(spec, remap)
        if target.endswith((".yaml", ".yml")):
            path = Path(f.path).parent / target
            display = os.path.join(os.path.dirname(f.display), target)
            node = self._build_file(path, display, f.stack, inner, spec.at("subtree"))
        else:
            subtrees = f.data.get("subtrees") or {}
            if target not in subtrees:
                hint = did_you_mean(target, set(subtrees))
                raise FileError(spec.at("subtree"), f"no subtree {target!r} in this file{hint}; a file include ends in .yaml")
            marker = (str(f.path), target)
            if marker in self._named_stack:
                chain = " -> ".join(n for _, n in (*self._named_stack, marker))
                raise FileError(spec.at("subtree"), f"subtree cycle: {chain}")
            self._named_stack.append(marker)
            try:
                node = self._node(f, subtrees[target], subtrees.at(target), inner)
            finally:
                self._named_stack.pop()
        if spec.get("name") is not None:
            if not isinstance(spec["name"], str):
                raise FileError(spec.at("name"), "a subtree's name is a string")
            node.name = spec["name"]
        own = spec.get("remap") or {}
        source = display if target.endswith((".yaml", ".yml")) else f.display
        origin = SubtreeOrigin(Path(target).stem if target.endswith((".yaml", ".yml")) else target, source,
                               {normalise_key(str(k)): normalise_key(str(v)) for k, v in own.items()})
        node.__dict__.setdefault("rowpilot_subtrees", []).append(origin)
        return node

    # -- values ----------------------------------------------------------
    def _typed(self, spec: MarkedDict, field_name: str, annotation: Any, default: Any) -> Any:
        if field_name not in spec:
            return default
        value = spec[field_name]
        problem = type_problem(value, annotation)
        if problem:
            raise FileError(spec.at(field_name), f"{field_name!r} {problem}")
        if annotation is float and isinstance(value, int):
            return float(value)
        return value


def _why_running(node: py_trees.behaviour.Behaviour) -> str:
    if isinstance(node, py_trees.decorators.Timeout):
        return "a timeout's clock starts when it starts"
    if isinstance(node, (py_trees.decorators.Retry, py_trees.decorators.Repeat)):
        return "it counts across ticks"
    if isinstance(node, py_trees.composites.Composite):
        return "a composite with memory resumes its running child"
    return "the leaf keeps what it set up while it runs"


def is_key_type(annotation: Any) -> bool:
    """A parameter naming a key (``KeyName``), a list of keys, or an optional key (``KeyName | None``)."""
    if annotation is KeyName:
        return True
    args = typing.get_args(annotation)
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        return set(args) == {KeyName, type(None)}
    return typing.get_origin(annotation) is list and args == (KeyName,)


_TREE_LINE = re.compile(rb"^tree\s*:", re.MULTILINE)


def _looks_like_tree(path: Path) -> bool:
    """Whether a file that failed to load has a top-level ``tree:`` line (then its own error is shown)."""
    try:
        if not path.is_file():  # a FIFO would wait for a writer, a device never ends
            return False
        with open(path, "rb") as fh:  # only the start: the file may be huge
            return _TREE_LINE.search(fh.read(MAX_TREE_BYTES)) is not None
    except OSError:
        return False


def _unique(errors: list[FileError]) -> list[FileError]:
    seen: set[str] = set()
    out = []
    for e in errors:
        if str(e) not in seen:
            seen.add(str(e))
            out.append(e)
    return out


def load_tree(path: str | Path, collect: bool = False,
              robot_base: tuple[dict[str, Any], Where] | None = None) -> LoadedTree:
    """Build the tree in ``path``; raises :class:`FileError` on any problem in the files.

    With ``collect`` every error found is raised at once (:class:`FileErrors`), as ``validate`` reports them.
    ``robot_base``: dotted fields of the robot model set before the tree's ``robot:`` (:class:`Builder`).
    """
    return Builder(collect=collect, robot_base=robot_base).load(path)


__all__ = ["load_tree", "LoadedTree", "Builder", "FileError", "type_problem", "type_name"]
