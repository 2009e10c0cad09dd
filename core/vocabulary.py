"""One type vocabulary for every user file: what a value must be, in words, and as JSON Schema.

The tree loader checks leaf parameters against their annotations, the JSON
Schema describes the same annotations, and field files check their numbers
with the same rules (a number is finite; true is not a number), so a
mistake reads the same wherever it is made. Annotations understood: int,
float, bool, str, dict, Any, ``Literal[...]``, ``list[T]``,
``tuple[T, T]`` (a list of exactly that many), ``T | None``, and rowpilot's
``KeyName`` and ``FlagName``.
"""

from __future__ import annotations

import math
import types
import typing
from typing import Any, Literal, Union

from rowpilot.core.keys import KeyName
from rowpilot.core.values import FLAG_NAMES, FlagName

_SIMPLE_NAMES = {int: "a whole number", float: "a number", bool: "true or false", str: "a string", dict: "a mapping"}
_JSON = {int: "integer", float: "number", bool: "boolean", str: "string", dict: "object"}


def _words(word: str, choices: list[str]) -> str:
    from rowpilot.core.yamlfile import did_you_mean  # yamlfile imports nothing of ours: no cycle, but keep it lazy

    return did_you_mean(word, choices)


def is_number(value: Any) -> bool:
    """A finite int or float (YAML's true/false and .nan/.inf are not numbers here)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def type_name(annotation: Any) -> str:
    """What a value of ``annotation`` is, in words: 'a number', 'one of 'left', 'right''."""
    if annotation is KeyName:
        return "a blackboard key"
    if annotation is FlagName:
        return "a flag name"
    if annotation is Any:
        return "any value"
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in args)
    if origin is list:
        return f"a list of {type_name(args[0])}" if args else "a list"
    if origin is tuple:
        return f"a list of {len(args)} {type_name(args[0]).split(' ', 1)[-1]}s" if args else "a list"
    if origin in (Union, types.UnionType):
        return " or ".join(type_name(a) for a in args if a is not type(None)) + " (or null)"
    return _SIMPLE_NAMES.get(annotation, getattr(annotation, "__name__", str(annotation)))


def type_problem(value: Any, annotation: Any) -> str | None:
    """None if ``value`` fits ``annotation``, else 'must be ..., not ...' (with a did-you-mean for choices)."""
    if annotation is Any:
        return None
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin in (Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        if any(a is not type(None) and type_problem(value, a) is None for a in args):
            return None
        return f"must be {type_name(annotation)}, not {value!r}"
    if origin is Literal:
        if value in args and not (isinstance(value, bool) and not any(a is value for a in args)):
            return None
        guess = _words(str(value), [str(a) for a in args]) if isinstance(value, str) else ""
        return f"must be {type_name(annotation)}, not {value!r}{guess}"
    if origin in (list, tuple):
        if not isinstance(value, list) or (origin is tuple and len(value) != len(args)):
            return f"must be {type_name(annotation)}, not {value!r}"
        for i, item in enumerate(value):
            item_type = args[min(i, len(args) - 1)] if args else Any
            p = type_problem(item, item_type)
            if p:
                return f"must be {type_name(annotation)}, not {value!r}" if origin is tuple else f"item {item!r}: {p}"
        return None
    if annotation is FlagName:
        if value in FLAG_NAMES:
            return None
        guess = _words(str(value), list(FLAG_NAMES)) if isinstance(value, str) else ""
        return f"must be a flag name ({', '.join(FLAG_NAMES)}), not {value!r}{guess}"
    if annotation is KeyName:
        return None if isinstance(value, str) and value.strip("/") else f"must be a blackboard key, not {value!r}"
    if annotation is bool:
        ok = isinstance(value, bool)
    elif annotation is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif annotation is float:
        ok = is_number(value)
    elif annotation in (str, dict):
        ok = isinstance(value, annotation)
    else:
        return None
    return None if ok else f"must be {type_name(annotation)}, not {value!r}"


def json_type(annotation: Any, key_examples: list[str] | None = None) -> dict[str, Any]:
    """The JSON Schema of a value of ``annotation`` (for the editor's completion and checks)."""
    if annotation is Any:
        return {}
    if annotation is KeyName:
        return {"type": "string", "description": "a blackboard key", "examples": key_examples or []}
    if annotation is FlagName:
        return {"enum": list(FLAG_NAMES)}
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is Literal:
        return {"enum": list(args)}
    if origin is list:
        return {"type": "array", "items": json_type(args[0], key_examples) if args else {}}
    if origin is tuple:
        return {"type": "array", "items": json_type(args[0], key_examples) if args else {},
                "minItems": len(args), "maxItems": len(args)}
    if origin in (Union, types.UnionType):
        return {"anyOf": [json_type(a, key_examples) if a is not type(None) else {"type": "null"} for a in args]}
    return {"type": _JSON[annotation]} if annotation in _JSON else {}


__all__ = ["is_number", "json_type", "type_name", "type_problem"]
