"""``switch``, ``when``/``unless`` and ``goto``: state machines expanded to plain py_trees composites.

BehaviorTree.CPP writes a state machine as one ``SwitchN`` node; py_trees has
no such node, and its idioms (``py_trees.idioms``) build patterns like it out
of composites instead. So does this module, so the display, the snapshot
visitors and the tick are py_trees' own:

``switch`` -> ``Selector(NAME)`` whose children are one ``Sequence(VALUE)``
per case, each starting with its guard ``Check(key == VALUE)`` (and the
default, if any, with ``key not in cases``). Exactly one guard holds, so the
switch returns the status of the case whose value the key holds, as SwitchN
does; a failing case never falls through to another.

``when: C, do: [...], goto: S`` -> ``Selector(not C, Sequence(..., key = S))``:
SUCCESS either way, the actions and the state change only when C holds.
``unless: C`` is the same with C's outcome reversed: ``Selector(C, ...)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import py_trees
from py_trees.common import ComparisonExpression

from rowpilot.behaviours.blackboard import Check, Set

Behaviour = py_trees.behaviour.Behaviour


@dataclass
class CaseSpec:
    value: Any
    body: list[Behaviour]


def _not_in(value: Any, values: tuple[Any, ...]) -> bool:
    return value not in values


def _short(key: str) -> str:
    return key.rsplit("/", 1)[-1]


def build_switch(name: str, key: str, cases: list[CaseSpec], default: list[Behaviour] | None) -> Behaviour:
    """A selector of guarded sequences, one per case (and the default, guarded by 'none of the cases')."""
    children: list[Behaviour] = []
    for case in cases:
        guard = Check(key=key, value=case.value)
        children.append(py_trees.composites.Sequence(name=str(case.value), memory=False, children=[guard, *case.body]))
    if default is not None:
        values = tuple(c.value for c in cases)
        guard = py_trees.behaviours.CheckBlackboardVariableValue(
            name=f"{_short(key)} not in {', '.join(map(str, values))}?",
            check=ComparisonExpression(variable=key, value=values, operator=_not_in),
        )
        children.append(py_trees.composites.Sequence(name="default", memory=False, children=[guard, *default]))
    return py_trees.composites.Selector(name=name, memory=False, children=children)


def build_goto(key: str, value: Any, name: str = "") -> Behaviour:
    """Set the enclosing switch's key: the next tick runs that case."""
    return Set(name or f"goto {value}", key=key, value=value)


def build_transition(
    name: str, when: bool, condition: Behaviour, actions: list[Behaviour], goto: tuple[str, Any] | None
) -> Behaviour:
    """``when``/``unless`` C: run the actions (then goto) if C holds (fails); SUCCESS in every case."""
    steps = list(actions)
    if goto is not None:
        steps.append(build_goto(*goto))
    then = steps[0] if len(steps) == 1 else py_trees.composites.Sequence(
        name=f"goto {goto[1]}" if goto else "do", memory=False, children=steps)
    test = py_trees.decorators.Inverter(name=f"not {condition.name}", child=condition) if when else condition
    label = name or f"{'when' if when else 'unless'} {condition.name}"
    return py_trees.composites.Selector(name=label, memory=False, children=[test, then])


__all__ = ["build_switch", "build_goto", "build_transition", "CaseSpec"]
