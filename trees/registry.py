"""Leaf types a tree file can name: rowpilot's own, py_trees' blackboard leaves, and custom ones.

rowpilot's leaves are py_trees ports classes, so importing them registers
them in py_trees' ports registry (by class name); this module reads that
registry, adds py_trees' non-ports leaves (Set, Check, ...), and turns each
``__init__`` signature into typed parameters for the loader and the schema.
A custom leaf is named by import path, ``my_pkg.leaves:Sprayer``.
"""

from __future__ import annotations

import importlib
import inspect
import re
import typing
from dataclasses import dataclass, field
from typing import Any, Callable

import py_trees
from py_trees.ports import PortsMixin, get_ports_registry

from rowpilot.behaviours import blackboard as bb_leaves

# Importing the leaf modules registers their classes with py_trees.ports.
from rowpilot.behaviours import counters, direction, flags, goals, headland, lidar, motors, readings  # noqa: F401
from rowpilot.behaviours import obstacles, rows, scan, turning  # noqa: F401  (the field mission)
from rowpilot.behaviours import homing, pose  # noqa: F401

REQUIRED = inspect.Parameter.empty


@dataclass
class Param:
    name: str
    annotation: Any
    default: Any  # REQUIRED when the tree file must give it
    doc: str = ""

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


@dataclass
class LeafType:
    name: str
    factory: Callable[..., py_trees.behaviour.Behaviour]
    params: dict[str, Param]
    ports: dict[str, str] = field(default_factory=dict)  # port -> default key
    port_access: dict[str, str] = field(default_factory=dict)  # port -> "read" / "write"
    doc: str = ""

    @property
    def summary(self) -> str:
        return self.doc.strip().splitlines()[0] if self.doc.strip() else ""


_ARG_LINE = re.compile(r"^\s{4,}(\w+):\s*(.+)$")


def _arg_docs(doc: str) -> dict[str, str]:
    """``name: text`` lines of a Google-style ``Args:`` section (continuations joined)."""
    out: dict[str, str] = {}
    if "Args:" not in doc:
        return out
    last = None
    for line in doc.split("Args:", 1)[1].splitlines():
        m = _ARG_LINE.match(line)
        if m and len(line) - len(line.lstrip()) <= 8:
            last = m.group(1)
            out[last] = m.group(2).strip()
        elif last and line.strip():
            out[last] += " " + line.strip()
        elif not line.strip() and last:
            last = None
    return out


def describe(name: str, factory: Callable[..., Any]) -> LeafType:
    target = factory.__init__ if inspect.isclass(factory) else factory
    hints = typing.get_type_hints(target)
    doc = inspect.getdoc(factory) or ""
    docs = _arg_docs(doc)
    params = {}
    for p in inspect.signature(target).parameters.values():
        if p.name in ("self", "name") or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        params[p.name] = Param(p.name, hints.get(p.name, Any), p.default, docs.get(p.name, ""))
    ports: dict[str, str] = {}
    access: dict[str, str] = {}
    if inspect.isclass(factory) and issubclass(factory, PortsMixin):
        wiring = getattr(factory, "WIRING", {})
        for port in factory.input_ports():
            ports[port], access[port] = wiring.get(port, ""), "read"
        for port in factory.output_ports():
            ports[port], access[port] = wiring.get(port, ""), "write"
    return LeafType(name, factory, params, ports, access, doc)


_PY_TREES_LEAVES = (bb_leaves.Set, bb_leaves.Check, bb_leaves.Compare, bb_leaves.Success, bb_leaves.Failure, bb_leaves.Running)


def builtin_leaf_types() -> dict[str, LeafType]:
    """Every leaf type a tree file can name without an import path."""
    out = {}
    for tag, cls in get_ports_registry().items():
        if cls.__module__.startswith("rowpilot."):
            out[tag] = describe(tag, cls)
    for fn in _PY_TREES_LEAVES:
        out[fn.__name__] = describe(fn.__name__, fn)
    return dict(sorted(out.items()))


class LeafImportError(Exception):
    pass


def import_leaf_type(path: str) -> LeafType:
    """Resolve ``package.module:Class`` to a leaf type (a py_trees Behaviour class or factory)."""
    module_name, _, attr = path.partition(":")
    if not module_name or not attr:
        raise LeafImportError(f"an import path is 'package.module:Name', not {path!r}")
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # noqa: BLE001 - any import failure is the user's to see
        raise LeafImportError(f"cannot import {module_name!r}: {exc}") from None
    try:
        factory = getattr(module, attr)
    except AttributeError:
        raise LeafImportError(f"module {module_name!r} has no {attr!r}") from None
    if inspect.isclass(factory) and not issubclass(factory, py_trees.behaviour.Behaviour):
        raise LeafImportError(f"{path} is not a py_trees Behaviour")
    if not callable(factory):
        raise LeafImportError(f"{path} is not a class or a factory")
    return describe(path, factory)
