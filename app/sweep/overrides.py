"""Set a leaf's parameter or an ``initial:`` value of a tree file for one run, without editing the files.

A sweep varies a tree's constants: ``GoalHandler.side_goal: [400, 450]``
names leaves (by node name; by a path of node names as ``rowpilot show``
draws them, ``Mission/Module/Picking/Picking state/STRAIGHT/In row?``, whose
any tail will do; or by leaf type, ``InRow``: every leaf that matches) and one
of their parameters; ``initial: {next_turn: [1, -1]}`` names a
blackboard value the tree starts with; ``robot.goals.speed_multiplier: [0.3,
0.35]`` a field of the mission's robot model (trees/robot_file.py), which every
leaf that uses it then reads. A constant that was a leaf's parameter before the
robot model (``MotorsOut.speed_multiplier``, ``ObstacleStop.length``) names
that field of the model, so older specs keep working.

A leaf parameter is set where the loader builds the leaf, so the value goes
through the same type checks and the leaf's own ``__init__`` as if it were
written in the file: the tree is built through the loader's public
``Builder(leaf_types=...)`` with each leaf type's factory wrapped. The first
build records which factory call made which node, and the built tree gives
each node its path; the second build passes the new value to exactly those
calls. Building is deterministic, so call ``k`` is the same leaf both times.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import py_trees

from rowpilot.core import keys as keymod
from rowpilot.behaviours.base import KeyName
from rowpilot.trees.loader import Builder, LoadedTree, type_problem
from rowpilot.trees.registry import LeafImportError, LeafType, builtin_leaf_types, import_leaf_type
from rowpilot.core.yamlfile import FileError, Where, did_you_mean

INITIAL = "initial"
ROBOT = "robot"


@dataclass(frozen=True)
class Override:
    """One varied setting: ``name`` as the spec writes it (also its column in runs.csv)."""

    name: str  # "GoalHandler.side_goal" or "initial.next_turn"
    target: str  # a node name or path; "" for an initial value
    param: str  # the leaf parameter, or the blackboard key of an initial value
    where: Where  # where the spec names it, for errors

    @property
    def initial(self) -> bool:
        return self.target == ""

    @property
    def robot(self) -> bool:
        return self.target == ROBOT


def leaf_override(text: str, where: Where) -> Override:
    """``NODE.param``, ``PATH/TO/NODE.param`` or ``robot.section.field`` -> an Override (FileError if malformed)."""
    if text.startswith(ROBOT + "."):
        return Override(text, ROBOT, text[len(ROBOT) + 1:], where)
    target, dot, param = text.rpartition(".")
    if not dot or not target.strip("/") or not param.isidentifier():
        raise FileError(where, f"an override names a leaf and a parameter, NODE.param or PATH/NODE.param, not {text!r}")
    return Override(text, target.strip("/"), param, where)


def initial_override(key: str, where: Where) -> Override:
    if not isinstance(key, str) or not key.strip("/"):
        raise FileError(where, f"an initial value names a blackboard key, not {key!r}")
    return Override(f"{INITIAL}.{key.strip('/')}", "", "/" + key.strip("/"), where)


class _Recorder:
    """Wraps leaf factories: records every call in order, and patches the calls it was told to."""

    def __init__(self, patches: dict[int, dict[str, Any]] | None = None) -> None:
        self.calls: list[tuple[LeafType, py_trees.behaviour.Behaviour]] = []
        self.patches = patches or {}

    def wrap(self, lt: LeafType) -> LeafType:
        real = lt.factory

        def factory(name: str | None = None, **kwargs: Any) -> py_trees.behaviour.Behaviour:
            kwargs.update(self.patches.get(len(self.calls), {}))
            node = real(name=name, **kwargs)
            self.calls.append((lt, node))
            return node

        factory.wrapped = True  # type: ignore[attr-defined]
        return dataclasses.replace(lt, factory=factory)


class _WrappedTypes(dict):
    """The loader's leaf-type table with every factory wrapped, custom ``pkg.mod:Class`` leaves included."""

    def __init__(self, recorder: _Recorder) -> None:
        super().__init__((n, recorder.wrap(lt)) for n, lt in builtin_leaf_types().items())
        self.recorder = recorder

    def get(self, name: Any, default: Any = None) -> Any:
        if name not in self and isinstance(name, str) and ":" in name:
            try:
                self[name] = self.recorder.wrap(import_leaf_type(name))
            except LeafImportError:
                return default  # the loader imports it again and reports the error at the leaf
        return super().get(name, default)

    def __setitem__(self, name: Any, lt: Any) -> None:
        if not getattr(lt.factory, "wrapped", False):
            lt = self.recorder.wrap(lt)
        super().__setitem__(name, lt)


def _build(path: str | Path, patches: dict[int, dict[str, Any]] | None = None,
           robot: tuple[dict[str, Any], Where] | None = None,
           base: tuple[dict[str, Any], Where] | None = None) -> tuple[LoadedTree, _Recorder]:
    recorder = _Recorder(patches)
    loaded = Builder(leaf_types=_WrappedTypes(recorder), robot_overrides=robot, robot_base=base).load(path)
    return loaded, recorder


def _robot_field(param: str) -> str | None:
    """The robot model's dotted field that a leaf parameter of old (``MotorsOut.speed_multiplier``) became."""
    from rowpilot.estimation.robot import describe_fields

    old = {"center": "command.neutral", "stop_command": "command.stop", "max_range": "lidar.range",
           "min_range": "lidar.min_range", "neutral": "command.neutral", "span": "command.span"}
    if param in old:
        return old[param]
    names = [name for name, *_ in describe_fields()]
    return next((n for n in names if n.rsplit(".", 1)[-1] == param), None)


def _paths(root: py_trees.behaviour.Behaviour) -> dict[int, str]:
    """id(node) -> its path of names from the root, joined with '/'."""
    out: dict[int, str] = {}

    def walk(node: py_trees.behaviour.Behaviour, prefix: str) -> None:
        path = f"{prefix}/{node.name}" if prefix else node.name
        out[id(node)] = path
        for child in node.children:
            walk(child, path)

    walk(root, "")
    return out


def _matches(target: str, path: str) -> bool:
    return path == target or path.endswith("/" + target)


def _is_key_param(annotation: Any) -> bool:
    return annotation is KeyName or typing.get_args(annotation) == (KeyName,)


def build_tree(path: str | Path, settings: dict[Override, Any] | None = None, display: str | None = None,
               robot_base: tuple[dict[str, Any], Where] | None = None) -> LoadedTree:
    """Load the tree in ``path`` with ``settings`` (Override -> value) applied, on ``robot_base`` (the simulated
    robot's geometry, app/sessions/field_robot.py: set before the tree's ``robot:`` and the overrides).

    Every problem is a :class:`FileError`: those in the tree files at their
    place, those of an override (no such leaf, no such parameter, a value of
    the wrong type) at the override's place in the sweep spec.
    """
    tree_name = display or str(path)
    loaded, rec = _build(path, base=robot_base)
    if not settings:
        return loaded
    paths = _paths(loaded.root)
    patches: dict[int, dict[str, Any]] = {}
    initial: dict[str, Any] = {}
    robot: dict[str, Any] = {}
    for ov, value in settings.items():
        if ov.initial:
            initial[ov.param] = _check_initial(ov, value, loaded, tree_name)
            continue
        if ov.robot:
            robot[ov.param] = value
            continue
        hits = [k for k, (lt, node) in enumerate(rec.calls)
                if _matches(ov.target, paths.get(id(node), "")) or ov.target == lt.name]
        if not hits:
            names = {node.name for _, node in rec.calls}
            raise FileError(ov.where, f"{ov.name}: no leaf {ov.target!r} in {tree_name}{did_you_mean(ov.target, names)}"
                            "; name a leaf by its node name or path (rowpilot show TREE)")
        for k in hits:
            lt = rec.calls[k][0]
            param = lt.params.get(ov.param)
            model = _robot_field(ov.param) if param is None and lt.takes_robot else None
            if model is not None:
                # A constant that was this leaf's before the robot model (MotorsOut.speed_multiplier): it is the
                # model's field now, and the run changes it for every leaf, as an edit of robot: would.
                robot[model] = value
                continue
            if param is None:
                raise FileError(ov.where, f"{ov.name}: leaf {ov.target} ({lt.name}) has no parameter {ov.param!r}"
                                f"{did_you_mean(ov.param, set(lt.params))}; its parameters: {', '.join(lt.params) or 'none'}")
            if _is_key_param(param.annotation):
                raise FileError(ov.where, f"{ov.name}: {ov.param!r} names a blackboard key; a sweep varies constants "
                                "(remap keys in the tree file)")
            problem = type_problem(value, param.annotation)
            if problem:
                raise FileError(ov.where, f"{ov.name}: {problem}")
            patches.setdefault(k, {})[ov.param] = float(value) if param.annotation is float else value
    if patches or robot:
        model = (robot, next(ov.where for ov in settings if not ov.initial)) if robot else None
        try:
            loaded, rec2 = _build(path, patches, model, robot_base)
        except FileError as exc:  # the leaf's own __init__ (or the robot model's check) refused the value
            bad = next(ov for ov in settings if not ov.initial)
            if model is not None and exc.where == model[1]:
                raise
            raise FileError(bad.where, f"with {_describe(settings)}: {exc.message}") from None
        if len(rec2.calls) != len(rec.calls):  # cannot happen while building is deterministic
            raise RuntimeError(f"{tree_name}: the tree built differently the second time")
    loaded.initial.update(initial)
    loaded.pinned = loaded.pinned | frozenset(initial)
    return loaded


def _check_initial(ov: Override, value: Any, loaded: LoadedTree, tree_name: str) -> Any:
    key = ov.param
    known = set(keymod.KEYS) | set(loaded.keys)
    if key not in known:
        raise FileError(ov.where, f"{ov.name}: unknown blackboard key {key!r}{did_you_mean(key, known)}")
    declared = keymod.KEYS.get(key)
    if declared is not None and declared.scalar is not None:
        problem = type_problem(value, declared.scalar)
        if problem:
            raise FileError(ov.where, f"{ov.name}: {problem}")
    return value


def _describe(settings: dict[Override, Any]) -> str:
    return ", ".join(f"{ov.name}={value!r}" for ov, value in settings.items())


def leaf_names(path: str | Path) -> list[str]:
    """The path of every leaf of a tree, in build order (for messages and the docs)."""
    loaded, rec = _build(path)
    paths = _paths(loaded.root)
    return [paths[id(node)] for _, node in rec.calls]


__all__ = ["Override", "build_tree", "leaf_override", "initial_override", "leaf_names", "INITIAL"]
