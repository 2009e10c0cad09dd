"""Stand-ins: nodes of a built tree replaced, for a test, by a leaf that does what the scenario says.

BehaviorTree.CPP's substitution rules (``BehaviorTreeFactory::addSubstitutionRule``
with a ``TestNodeConfig``) replace the nodes whose path matches a pattern by a
``TestNode`` that returns a given status, optionally after a delay, and runs a
script when it completes. A rowpilot stand-in does the same on a py_trees tree:

- it is chosen by the node's **name** (``node: FollowRoute``), its **path**
  (``node: Mission/*/GoHome``: the names from the root joined by ``/``, any
  pattern with a ``/`` is matched against the path) or its **leaf type**
  (``type: HeadlandTurn``, the registered type or the class name); ``*`` and
  ``?`` are wildcards (``fnmatch``), and every node that matches is replaced;
- it returns ``returns``: one status, or a list, one per tick it is ticked,
  the last repeated; with ``running_for`` it returns RUNNING for that long
  (the bound clock, so simulated time in a simulation) after each start, then
  ``returns`` (BehaviorTree.CPP's ``async_delay``);
- each time it returns SUCCESS or FAILURE it writes ``writes`` (key: value),
  as a TestNode's ``post_script``.

It keeps the replaced node's name (so paths, displays and coverage still
read the same) and its subtree marks (so ``export`` still writes the SubTree).
"""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass, field
from typing import Any, Callable

import py_trees
from py_trees.common import Access, Status

from rowpilot.core.yamlfile import FileError, Where

STATUSES = {"SUCCESS": Status.SUCCESS, "FAILURE": Status.FAILURE, "RUNNING": Status.RUNNING}


@dataclass(frozen=True, eq=False)
class StandInSpec:
    """One ``stand_ins:`` item, as read from the scenario file."""

    pattern: str
    by: str  # "name", "path" or "type"
    returns: tuple[Status, ...]
    running_for: float | None = None
    writes: dict[str, Any] = field(default_factory=dict)
    where: Where = Where("", 1, 1)

    @property
    def text(self) -> str:
        return f"{'type' if self.by == 'type' else 'node'} {self.pattern}"


class StandIn(py_trees.behaviour.Behaviour):
    """A scripted leaf in place of a node (see the module docstring).

    Reads: the clock bound as ``clock`` (with ``running_for``). Writes: the
    keys of ``writes``, each time it completes. Returns: ``returns`` in turn
    (the last repeated), RUNNING first for ``running_for`` s after each start.
    """

    def __init__(self, name: str, spec: StandInSpec) -> None:
        super().__init__(name=name)
        self.spec = spec
        self.ticks = 0
        self.started = 0.0
        self.clock: Callable[[], float] | None = None
        self.bb = self.attach_blackboard_client(name=f"StandIn {name}")
        for key in spec.writes:
            self.bb.register_key(key=key, access=Access.WRITE)

    def setup(self, **kwargs: Any) -> None:
        if self.spec.running_for is not None:
            clock = kwargs.get("clock")
            if clock is None:
                raise RuntimeError(f"stand-in {self.name}: 'running_for' needs a clock (a simulation binds one; "
                                   "a replayed capture needs 'clock' lines)")
            self.clock = clock

    def initialise(self) -> None:
        if self.clock is not None:
            self.started = self.clock()

    def update(self) -> Status:
        if self.clock is not None and self.clock() - self.started < (self.spec.running_for or 0.0) - 1e-9:
            return Status.RUNNING
        returns = self.spec.returns
        status = returns[min(self.ticks, len(returns) - 1)]
        self.ticks += 1
        if status is not Status.RUNNING:
            for key, value in self.spec.writes.items():
                self.bb.set(key, value)
        return status


def node_path(node: py_trees.behaviour.Behaviour) -> str:
    """The names from the root down to ``node``, joined by ``/``."""
    names = []
    n: py_trees.behaviour.Behaviour | None = node
    while n is not None:
        names.append(n.name)
        n = n.parent
    return "/".join(reversed(names))


def leaf_type(node: py_trees.behaviour.Behaviour) -> str:
    origin = getattr(node, "rowpilot_leaf", None)
    return origin.type if origin is not None else type(node).__name__


def matches(spec: StandInSpec, node: py_trees.behaviour.Behaviour) -> bool:
    if spec.by == "type":
        t = leaf_type(node)
        return fnmatch.fnmatchcase(t, spec.pattern) or fnmatch.fnmatchcase(t.rpartition(":")[2], spec.pattern) \
            or fnmatch.fnmatchcase(type(node).__name__, spec.pattern)
    if spec.by == "path":
        return fnmatch.fnmatchcase(node_path(node), spec.pattern)
    return fnmatch.fnmatchcase(node.name, spec.pattern)


def substitute(root: py_trees.behaviour.Behaviour, specs: list[StandInSpec]) -> tuple[py_trees.behaviour.Behaviour, list[int]]:
    """Replace the nodes each spec matches (the first spec that matches a node wins); the new root, and each spec's count.

    A spec that matches nothing is a FileError at its line: a stand-in for a
    node the tree does not have tests nothing.
    """
    counts = [0] * len(specs)

    def visit(node: py_trees.behaviour.Behaviour) -> py_trees.behaviour.Behaviour:
        for i, spec in enumerate(specs):
            if matches(spec, node):
                counts[i] += 1
                return _stand_in(node, spec)
        for i, child in enumerate(list(node.children)):
            new = visit(child)
            if new is not child:
                _replace_child(node, i, child, new)
        return node

    new_root = visit(root)
    for spec, n in zip(specs, counts):
        if n == 0:
            raise FileError(spec.where, f"no node of the tree matches stand-in {spec.text!r}")
    return new_root, counts


def _stand_in(node: py_trees.behaviour.Behaviour, spec: StandInSpec) -> StandIn:
    new = StandIn(node.name, spec)
    new.parent = node.parent
    marks = getattr(node, "rowpilot_subtrees", None)
    if marks:
        new.rowpilot_subtrees = list(marks)
    new.rowpilot_stand_in = node  # what it replaced (coverage maps it back)
    return new


def _replace_child(parent: py_trees.behaviour.Behaviour, i: int, old: py_trees.behaviour.Behaviour,
                   new: py_trees.behaviour.Behaviour) -> None:
    parent.children[i] = new
    new.parent = parent
    if isinstance(parent, py_trees.decorators.Decorator):
        parent.decorated = new
    if isinstance(parent, py_trees.composites.Parallel):
        policy = parent.policy
        if isinstance(policy, py_trees.common.ParallelPolicy.SuccessOnSelected):
            policy.children = [new if c is old else c for c in policy.children]
    current = getattr(parent, "current_child", None)
    if current is old:
        parent.current_child = new


__all__ = ["StandIn", "StandInSpec", "STATUSES", "substitute", "node_path", "leaf_type", "matches"]
