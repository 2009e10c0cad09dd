"""py_trees' own blackboard and status leaves, offered to tree files under short names.

These are thin factories, not new behaviours: each returns the py_trees class
it names, so trees use py_trees' implementations and display.
"""

from __future__ import annotations

import operator
from typing import Any, Literal

import py_trees
from py_trees.common import ComparisonExpression

from rowpilot.behaviours.base import KeyName

Operator = Literal["==", "!=", "<", "<=", ">", ">="]
OPERATORS = {
    "==": operator.eq,
    "!=": operator.ne,
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
}


def Set(name: str | None = None, *, key: KeyName, value: Any) -> py_trees.behaviour.Behaviour:  # noqa: N802
    """Write ``value`` to ``key`` (py_trees SetBlackboardVariable). Returns SUCCESS.

    Args:
        key: the blackboard key to write.
        value: the value to write.
    """
    return py_trees.behaviours.SetBlackboardVariable(
        name=name or f"{key.rsplit('/', 1)[-1]} = {value}", variable_name=key, variable_value=value, overwrite=True
    )


def Check(  # noqa: N802
    name: str | None = None, *, key: KeyName, op: Operator = "==", value: Any
) -> py_trees.behaviour.Behaviour:
    """Compare ``key`` with a value (py_trees CheckBlackboardVariableValue).

    Returns SUCCESS if ``key op value`` holds, FAILURE otherwise or if the key is unset.

    Args:
        key: the blackboard key to read.
        op: the comparison.
        value: the value to compare with.
    """
    return py_trees.behaviours.CheckBlackboardVariableValue(
        name=name or f"{key.rsplit('/', 1)[-1]} {op} {value}?",
        check=ComparisonExpression(variable=key, value=value, operator=OPERATORS[op]),
    )


def Compare(  # noqa: N802
    name: str | None = None, *, key: KeyName, op: Operator = "==", other: KeyName
) -> py_trees.behaviour.Behaviour:
    """Compare two keys (py_trees CompareBlackboardVariables). SUCCESS if ``key op other``.

    Args:
        key: the left-hand key.
        op: the comparison.
        other: the right-hand key.
    """
    return py_trees.behaviours.CompareBlackboardVariables(
        name=name or f"{key.rsplit('/', 1)[-1]} {op} {other.rsplit('/', 1)[-1]}?",
        var1_key=key,
        var2_key=other,
        operator=OPERATORS[op],
    )


def Success(name: str | None = None) -> py_trees.behaviour.Behaviour:  # noqa: N802
    """Always SUCCESS (py_trees Success)."""
    return py_trees.behaviours.Success(name=name or "Success")


def Failure(name: str | None = None) -> py_trees.behaviour.Behaviour:  # noqa: N802
    """Always FAILURE (py_trees Failure)."""
    return py_trees.behaviours.Failure(name=name or "Failure")


def Running(name: str | None = None) -> py_trees.behaviour.Behaviour:  # noqa: N802
    """Always RUNNING (py_trees Running)."""
    return py_trees.behaviours.Running(name=name or "Running")
