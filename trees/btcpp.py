"""A built tree as BehaviorTree.CPP v4 XML, so Groot2 can open and monitor it.

The mapping follows BehaviorTree.CPP's own writer (``WriteTreeToXML`` in
``src/xml_parsing.cpp``):

- every subtree include becomes ``<SubTree ID=...>`` with ``_autoremap="true"``
  (rowpilot's blackboard is one global board, so a key not remapped means the
  same key inside and out) and one attribute per remap, and its body a
  ``<BehaviorTree ID=...>``;
- py_trees' composites map to their BehaviorTree.CPP equivalents: a sequence
  or selector without memory re-ticks from its first child every tick, which
  is ``ReactiveSequence`` / ``ReactiveFallback``; with memory it resumes the
  running child and starts over after a failure, which is ``Sequence`` /
  ``Fallback``; decorators with an equivalent use it, the others keep their
  py_trees name as a custom decorator declared in ``<TreeNodesModel>``;
  a parallel is BehaviorTree.CPP's ``Parallel``, whose completed children wait
  for the others (py_trees' ``synchronise``): a parallel that is not
  synchronised (the field mission's root, which ticks sense, decide and act
  every tick) has no BehaviorTree.CPP equivalent, and is written as
  ``Parallel`` too, with ``_synchronise="false"`` (kept and ignored by
  BehaviorTree.CPP, read back by ``rowpilot import``), so Groot2 draws and
  monitors it (its statuses are rowpilot's, as py_trees ticks it);
- a leaf is its registered type with its ports as ``{entry}`` references and
  the parameters its file gives as literal attributes; ``<TreeNodesModel>``
  declares each leaf type with its ports (direction from the leaf's
  blackboard access) and parameters (type, default, description). A leaf
  that writes no key is a ``Condition``, any other an ``Action``.

Blackboard keys become entry names by dropping the leading ``/`` and writing
``/`` as ``__`` (``/go_home/counter`` -> ``go_home__counter``): BehaviorTree.CPP
forbids ``/`` in port names, and a SubTree's remap attributes are port names.

What the tree file holds beyond the nodes travels in ``<TreeNodesModel>``,
where BehaviorTree.CPP and Groot2 keep it, so ``rowpilot import`` can bring
it back (trees/btcpp_import.py): the main tree's ``<SubTree>`` model lists
the ``initial:`` values as ports with a ``default``, and the keys the file
declares under ``keys:`` (their description as the port's text); a custom
leaf's model names its import path in ``<MetadataFields><Metadata
python="package.module:Class"/>``; a decorator with no BehaviorTree.CPP
equivalent carries its parameters as attributes its model declares.

With ``metadata=True`` the XML is what a Groot2 publisher serves: one
``<BehaviorTree>`` per subtree instance with ``_fullpath``, and a ``_uid`` on
every node (numbered depth first from 1, a ``SubTree`` before its body, as
BehaviorTree.CPP numbers them). :class:`Export` keeps the uid -> node map the
monitor needs.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from typing import Any

import py_trees

from rowpilot.trees.loader import LeafOrigin, LoadedTree, SubtreeOrigin, is_key_type, type_name
from rowpilot.trees.registry import LeafType

_C = py_trees.composites
_D = py_trees.decorators

#: py_trees decorators with a BehaviorTree.CPP equivalent: class -> (ID, attributes from the decorator).
_BUILTIN_DECORATORS: dict[type, tuple[str, Any]] = {
    _D.Inverter: ("Inverter", lambda d: {}),
    _D.Timeout: ("Timeout", lambda d: {"msec": str(round(d.duration * 1000))}),
    _D.Retry: ("RetryUntilSuccessful", lambda d: {"num_attempts": str(d.num_failures)}),
    _D.Repeat: ("Repeat", lambda d: {"num_cycles": str(d.num_success)}),
    # FailureIsSuccess leaves SUCCESS and RUNNING alone, as ForceSuccess does.
    _D.FailureIsSuccess: ("ForceSuccess", lambda d: {}),
    _D.SuccessIsFailure: ("ForceFailure", lambda d: {}),
}


def entry(key: str) -> str:
    """The BehaviorTree.CPP entry name of a rowpilot blackboard key."""
    return key.lstrip("/").replace("/", "__")


def _literal(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return ";".join(_literal(v) for v in value)  # BehaviorTree.CPP's vector notation
    return str(value)


@dataclass
class Export:
    """The XML, and for monitoring which py_trees node each uid stands for."""

    xml: str
    # uid -> the node whose status it shows (a SubTree element shows its body's root)
    nodes: dict[int, py_trees.behaviour.Behaviour] = field(default_factory=dict)
    # subtree instance path -> the keys its leaves touch (for Groot2's blackboard request)
    instances: dict[str, set[str]] = field(default_factory=dict)
    main_tree: str = ""


class _Writer:
    def __init__(self, metadata: bool, loaded: LoadedTree | None = None) -> None:
        self.metadata = metadata
        self.loaded = loaded
        self.root = ET.Element("root", {"BTCPP_format": "4"})
        self.export = Export("")
        self.next_uid = 1
        self.defined: set[str] = set()
        self.ids: dict[tuple[str, str], str] = {}  # (source file, id) -> unique BehaviorTree ID
        self.models: dict[str, ET.Element] = {}
        self.paths: set[str] = set()

    def tree_id(self, origin: SubtreeOrigin) -> str:
        key = (origin.source, origin.id)
        if key not in self.ids:
            base, n = origin.id, 2
            candidate = base
            while candidate in self.ids.values():
                candidate, n = f"{base}_{n}", n + 1
            self.ids[key] = candidate
        return self.ids[key]

    def uid(self, node: py_trees.behaviour.Behaviour) -> int:
        uid = self.next_uid
        self.next_uid += 1
        self.export.nodes[uid] = node
        return uid

    def behaviour_tree(self, tid: str, fullpath: str, node: py_trees.behaviour.Behaviour, depth: int) -> None:
        """Emit one <BehaviorTree>: per instance with metadata, once per ID without."""
        if not self.metadata and tid in self.defined:
            self._walk_silently(node, depth)
            return
        self.defined.add(tid)
        attrs = {"ID": tid}
        if self.metadata:
            attrs["_fullpath"] = fullpath
        bt = ET.SubElement(self.root, "BehaviorTree", attrs)
        keys: set[str] = set()
        self.export.instances[fullpath or tid] = keys
        self.node(bt, node, depth, fullpath, keys)

    def _walk_silently(self, node: py_trees.behaviour.Behaviour, depth: int) -> None:
        # A repeated definition is not written again, but its nodes still get uids.
        scratch = ET.Element("scratch")
        self.node(scratch, node, depth, "", set())

    def node(self, parent: ET.Element, node: py_trees.behaviour.Behaviour, depth: int, path: str, keys: set[str]) -> None:
        origins: list[SubtreeOrigin] = getattr(node, "rowpilot_subtrees", [])
        if depth < len(origins):
            origin = origins[len(origins) - 1 - depth]  # outermost first
            tid = self.tree_id(origin)
            name = node.name if depth == 0 else origin.id
            attrs = {"ID": tid, "name": name, "_autoremap": "true"}
            fullpath = f"{path}/{name}" if path else name
            uid = self.uid(node)
            if fullpath in self.paths:
                fullpath = f"{fullpath}::{uid}"
            self.paths.add(fullpath)
            if self.metadata:
                attrs["_fullpath"] = fullpath
                attrs["_uid"] = str(uid)
            for inner, outer in origin.remap.items():
                attrs[entry(inner)] = "{" + entry(outer) + "}"
                keys.add(outer)
            parent.append(ET.Element("SubTree", attrs))
            self.behaviour_tree(tid, fullpath, node, depth + 1)
            return
        for client in node.blackboards:  # every key a node touches, whoever built it
            keys.update(client.remappings.values())
        tag, attrs = self.describe(node, keys)
        attrs = {"name": node.name, **attrs}
        if self.metadata:
            attrs = {"name": node.name, "_uid": str(self.uid(node)), **{k: v for k, v in attrs.items() if k != "name"}}
        else:
            self.uid(node)
        elem = ET.SubElement(parent, tag, attrs)
        for child in node.children:
            self.node(elem, child, 0, path, keys)

    def describe(self, node: py_trees.behaviour.Behaviour, keys: set[str]) -> tuple[str, dict[str, str]]:
        if isinstance(node, (_C.Sequence, _C.Selector)):
            reactive = not node.memory
            if isinstance(node, _C.Sequence):
                return ("ReactiveSequence" if reactive else "Sequence"), {}
            return ("ReactiveFallback" if reactive else "Fallback"), {}
        if isinstance(node, _C.Parallel):
            return self.parallel(node)
        if isinstance(node, _D.Decorator):
            builtin = next((_BUILTIN_DECORATORS[c] for c in type(node).__mro__ if c in _BUILTIN_DECORATORS), None)
            if builtin is not None:
                return builtin[0], builtin[1](node)
            tag = type(node).__name__
            attrs, ports = self.decorator_params(node, keys)
            self.model("Decorator", tag, ports)
            return tag, attrs
        origin: LeafOrigin | None = getattr(node, "rowpilot_leaf", None)
        if origin is None:  # a leaf built outside the loader: its class, no ports known
            tag = type(node).__name__
            self.model("Action", tag, [])
            return tag, {}
        return self.leaf(node, origin, keys)

    def decorator_params(self, node: py_trees.behaviour.Behaviour, keys: set[str]) -> tuple[dict[str, str], list]:
        """A custom decorator's parameters as the tree file gave them (``one_shot``'s policy, ``status_to_blackboard``'s key)."""
        details = self.loaded.details.get(node.id) if self.loaded is not None else None
        if details is None:
            return {}, []
        attrs: dict[str, str] = {}
        ports: list[tuple[str, str, str, Any, str]] = []
        for pname, value in details.params.items():
            if not isinstance(value, (str, int, float, bool)):
                continue  # eternal_guard's condition: a mapping, no attribute holds it
            if isinstance(value, str) and value.startswith("/"):
                attrs[pname] = "{" + entry(value) + "}"
                keys.add(value)
                ports.append(("input_port", pname, "key", None, ""))
            else:
                attrs[pname] = _literal(value)
                ports.append(("input_port", pname, type(value).__name__, None, ""))
        return attrs, ports

    def parallel(self, node: py_trees.composites.Parallel) -> tuple[str, dict[str, str]]:
        policy = node.policy
        n = len(node.children)
        # BehaviorTree.CPP's Parallel keeps a finished child finished (py_trees' synchronise): one that is not
        # says so in an attribute BehaviorTree.CPP keeps and ignores (a leading _ is no port), for rowpilot import.
        unsynchronised = {"_synchronise": "false"} if getattr(policy, "synchronise", True) is False else {}
        if isinstance(policy, py_trees.common.ParallelPolicy.SuccessOnAll):
            return "Parallel", {"success_count": str(n), "failure_count": "1", **unsynchronised}
        if isinstance(policy, py_trees.common.ParallelPolicy.SuccessOnOne):
            return "Parallel", {"success_count": "1", "failure_count": str(n)}
        # SuccessOnSelected has no BehaviorTree.CPP equivalent: a custom control.
        self.model("Control", "ParallelSuccessOnSelected", [("input_port", "selected", "std::string", None, "")])
        selected = ";".join(c.name for c in policy.children)
        return "ParallelSuccessOnSelected", {"selected": selected, **unsynchronised}

    def leaf(self, node: py_trees.behaviour.Behaviour, origin: LeafOrigin, keys: set[str]) -> tuple[str, dict[str, str]]:
        lt = origin.leaf_type
        tag = origin.type.rpartition(":")[2]
        written = {k for client in node.blackboards for k in client.write}
        attrs: dict[str, str] = {}
        for port, key in origin.ports.items():
            attrs[port] = "{" + entry(key) + "}"
            keys.add(key)
        for pname, value in origin.params.items():
            if _is_key_param(lt, pname):
                refs = value if isinstance(value, list) else [value]
                attrs[pname] = ";".join("{" + entry(_abs(str(v))) + "}" for v in refs)
                keys.update(_abs(str(v)) for v in refs)
            else:
                attrs[pname] = _literal(value)
        kind = "Action" if written else "Condition"
        self.model(kind, tag, _ports_of(lt), python=origin.type if ":" in origin.type else None)
        return tag, attrs

    def model(self, kind: str, tag: str, ports: list[tuple[str, str, str, Any, str]], python: str | None = None) -> None:
        if tag in self.models:
            return
        elem = ET.Element(kind, {"ID": tag})
        if python is not None:  # a custom leaf: where its class is, for rowpilot import
            ET.SubElement(ET.SubElement(elem, "MetadataFields"), "Metadata", {"python": python})
        for direction, name, typ, default, doc in ports:
            attrs = {"name": name, "type": typ}
            if default is not None:
                attrs["default"] = _literal(default)
            port = ET.SubElement(elem, direction, attrs)
            if doc:
                port.text = doc
        self.models[tag] = elem


def _abs(key: str) -> str:
    return key if key.startswith("/") else "/" + key


def _is_key_param(lt: LeafType, pname: str) -> bool:
    return is_key_type(lt.params[pname].annotation)


def _ports_of(lt: LeafType) -> list[tuple[str, str, str, Any, str]]:
    out: list[tuple[str, str, str, Any, str]] = []
    cls = lt.factory if isinstance(lt.factory, type) else None
    for port, access in lt.port_access.items():
        info = None
        if cls is not None:
            info = (cls.input_ports() if access == "read" else cls.output_ports()).get(port)
        typ = getattr(getattr(info, "type", None), "__name__", "any")
        doc = getattr(info, "description", "") or ""
        out.append(("input_port" if access == "read" else "output_port", port, typ, None, doc))
    for pname, param in lt.params.items():
        default = None if param.required else param.default
        if default is not None and not isinstance(default, (bool, int, float, str, list, tuple)):
            default = None
        direction = "input_port"
        out.append((direction, pname, type_name(param.annotation), default, param.doc))
    return out


def _main_model(tid: str, loaded: LoadedTree) -> ET.Element | None:
    """The main tree's SubTree model: its initial values as ports with defaults, its declared keys as ports."""
    ports = []
    scalar = {bool: "bool", int: "int", float: "double", str: "std::string"}
    for key, value in loaded.initial.items():
        if isinstance(value, (bool, int, float, str)):
            typ = scalar[type(value)]
        elif isinstance(value, (list, tuple)) and value and all(type(v) is type(value[0]) in scalar for v in value):
            typ = f"std::vector<{scalar[type(value[0])]}>"  # BehaviorTree.CPP's a;b;c
        else:
            continue
        ports.append(("inout_port", {"name": entry(key), "type": typ, "default": _literal(value)}, loaded.keys.get(key, "")))
    for key, doc in loaded.keys.items():
        if key not in loaded.initial:
            ports.append(("inout_port", {"name": entry(key)}, doc))
    if not ports:
        return None
    for _, attrs, _ in ports:  # a state key the file declares: its values, for rowpilot import
        values = loaded.key_values.get("/" + attrs["name"].replace("__", "/"))
        if values:
            attrs["values"] = _literal(list(values))
    elem = ET.Element("SubTree", {"ID": tid})
    for direction, attrs, doc in ports:
        port = ET.SubElement(elem, direction, attrs)
        if doc:
            port.text = doc
    return elem


def export(loaded: LoadedTree, metadata: bool = False) -> Export:
    """BehaviorTree.CPP v4 XML of a loaded tree (``metadata``: uids and paths, as a Groot2 publisher serves)."""
    w = _Writer(metadata, loaded)
    main = loaded.files[0].stem if loaded.files else "main"
    w.root.set("main_tree_to_execute", main)
    w.export.main_tree = main
    w.behaviour_tree(main, "", loaded.root, 0)
    models = ET.SubElement(w.root, "TreeNodesModel")
    main_model = _main_model(main, loaded)
    if main_model is not None:
        models.append(main_model)
    for tag in sorted(w.models):
        models.append(w.models[tag])
    ET.indent(w.root, space="    ")
    w.export.xml = ET.tostring(w.root, encoding="unicode") + "\n"
    return w.export
