"""Leaf types a tree file can name: rowpilot's own, py_trees' blackboard leaves, and custom ones.

rowpilot's leaves are py_trees ports classes, so importing them registers
them in py_trees' ports registry (by class name); this module reads that
registry, adds py_trees' non-ports leaves (Set, Check, ...), and turns each
``__init__`` signature into typed parameters for the loader and the schema.
A custom leaf is named by import path, ``my_pkg.leaves:Sprayer``.
"""

from __future__ import annotations

import functools
import importlib
import inspect
import re
import sys
import typing
from dataclasses import dataclass, field
from typing import Any, Callable

import py_trees
from py_trees.ports import PortsMixin, get_ports_registry

from rowpilot.behaviours import blackboard as bb_leaves

# Importing the leaf modules registers their classes with py_trees.ports.
from rowpilot.behaviours import counters, direction, flags, goals, headland, lidar, motors, readings  # noqa: F401
from rowpilot.behaviours import obstacles, rows, scan, turning  # noqa: F401  (the field mission)
from rowpilot.behaviours import across, homing, pose, put_back  # noqa: F401
from rowpilot.behaviours import help as help_leaves, recovery, watch  # noqa: F401  (recovery, the call for help, the field watch)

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
    #: parameter -> the key parameter or port it is written to (checked against the key's declared values)
    value_writes: dict[str, str] = field(default_factory=dict)
    #: parameter -> the key parameter it is compared with for equality (Check)
    value_compares: dict[str, str] = field(default_factory=dict)
    #: how the factory takes ``name``: "optional" (passed only when the tree gives one, so a plain
    #: py_trees behaviour keeps its own default), "required" (the type's name when the tree gives none), "none"
    name_param: str = "optional"
    #: the factory takes ``robot``: the loader passes the mission's RobotModel (the tree's ``robot:``)
    takes_robot: bool = False
    #: port -> what it means, in words (its PortInformation's description)
    port_docs: dict[str, str] = field(default_factory=dict)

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
    try:
        hints = typing.get_type_hints(target)
    except Exception:  # noqa: BLE001 - an unresolvable annotation only loses the type check
        hints = {}
    doc = inspect.getdoc(factory) or ""
    docs = _arg_docs(doc)
    params = {}
    for p in inspect.signature(target).parameters.values():
        if p.name in ("self", "name", "robot") or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        params[p.name] = Param(p.name, hints.get(p.name, Any), p.default, docs.get(p.name, ""))
    ports: dict[str, str] = {}
    access: dict[str, str] = {}
    port_docs: dict[str, str] = {}
    if inspect.isclass(factory) and issubclass(factory, PortsMixin):
        wiring = getattr(factory, "WIRING", {})
        for attr in ("INPUT_PORTS", "OUTPUT_PORTS"):
            if not isinstance(getattr(factory, attr, None), dict):
                raise LeafImportError(f"{name} declares no {attr}: a ports leaf declares both "
                                      "(an empty dict when it has none)")
        for port, info in factory.input_ports().items():
            ports[port], access[port] = wiring.get(port, ""), "read"
            port_docs[port] = getattr(info, "description", "") or ""
        for port, info in factory.output_ports().items():
            ports[port], access[port] = wiring.get(port, ""), "write"
            port_docs[port] = getattr(info, "description", "") or ""
    signature = inspect.signature(target).parameters
    name_param = "none"
    if "name" in signature:
        name_param = "required" if signature["name"].default is REQUIRED else "optional"
    elif any(p.kind is p.VAR_KEYWORD for p in signature.values()):
        name_param = "optional"
    writes = dict(_VALUE_WRITES.get(name, getattr(factory, "VALUE_WRITES", {})))
    return LeafType(name, factory, params, ports, access, doc, writes, dict(_VALUE_COMPARES.get(name, {})), name_param,
                    "robot" in signature, port_docs)


# Which parameter of py_trees' blackboard leaves writes (or compares) the value of which key parameter.
_VALUE_WRITES = {"Set": {"value": "key"}}
_VALUE_COMPARES = {"Check": {"value": "key"}}


_PY_TREES_LEAVES = (bb_leaves.Set, bb_leaves.Check, bb_leaves.Compare, bb_leaves.Success, bb_leaves.Failure, bb_leaves.Running)


def builtin_leaf_types() -> dict[str, LeafType]:
    """Every leaf type a tree file can name without an import path (a fresh dict: callers add to it)."""
    return dict(_builtin_leaf_types())


@functools.lru_cache(maxsize=1)
def _builtin_leaf_types() -> dict[str, LeafType]:
    # Described once per process: reading every signature and docstring is most of a small tree's load time.
    out = {}
    for tag, cls in get_ports_registry().items():
        if cls.__module__.startswith("rowpilot."):
            out[tag] = describe(tag, cls)
    for fn in _PY_TREES_LEAVES:
        out[fn.__name__] = describe(fn.__name__, fn)
    return dict(sorted(out.items()))


class LeafImportError(Exception):
    pass


_MODULE_NAME = re.compile(r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$")


def import_leaf_type(path: str, search: tuple[str, ...] = ()) -> LeafType:
    """Resolve ``package.module:Class`` to a leaf type: a py_trees Behaviour subclass, nothing else.

    The module is imported (which runs its top-level code, as pytest runs a
    conftest) with the folders in ``search`` (the tree file's folder, the
    current folder) in front of ``sys.path``; then only a class that
    subclasses py_trees' Behaviour is accepted, so nothing else in the module
    is ever called with the tree's parameters.
    """
    module_name, _, attr = path.partition(":")
    if not _MODULE_NAME.match(module_name) or not attr.isidentifier():
        raise LeafImportError(f"an import path is 'package.module:Class', not {path!r}")
    added = [d for d in search if d not in sys.path]
    sys.path[:0] = added
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # noqa: BLE001 - any import failure is the user's to see
        hint = ""
        if "appears in both input and output ports" in str(exc):
            hint = ("; a port the leaf reads and writes is declared once, in OUTPUT_PORTS "
                    "(py_trees' write access includes reading)")
        where = ", ".join(search) or "sys.path"
        raise LeafImportError(f"cannot import {module_name!r}: {type(exc).__name__}: {exc}{hint} "
                              f"(looked in {where} and the installed packages)") from None
    finally:
        for d in added:
            if d in sys.path:
                sys.path.remove(d)
    factory = getattr(module, attr, None)
    if factory is None:
        classes = [n for n, v in vars(module).items() if inspect.isclass(v) and issubclass(v, py_trees.behaviour.Behaviour)
                   and v.__module__ == module.__name__]
        raise LeafImportError(f"module {module_name!r} has no {attr!r}{_guess(attr, classes)}")
    if not (inspect.isclass(factory) and issubclass(factory, py_trees.behaviour.Behaviour)):
        raise LeafImportError(f"{path} is not a py_trees Behaviour subclass; a custom leaf must be one")
    return describe(path, factory)


def _guess(word: str, choices: list[str]) -> str:
    from rowpilot.core.yamlfile import did_you_mean

    return did_you_mean(word, choices)
