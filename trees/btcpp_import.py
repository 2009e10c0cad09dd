"""BehaviorTree.CPP v4 XML (as Groot2 saves it) back into a rowpilot tree file: the export (btcpp.py) the other way.

What maps (and what ``rowpilot export`` writes):

- ``Sequence`` / ``Fallback`` -> ``sequence`` / ``selector`` with memory,
  ``ReactiveSequence`` / ``ReactiveFallback`` -> without; ``Parallel`` with
  ``success_count`` = all children and ``failure_count`` 1 -> success_on_all,
  1 and all -> success_on_one; ``ParallelSuccessOnSelected`` (the export's)
  -> success_on_selected; ``Switch2`` .. ``Switch6`` -> ``switch`` (its
  last child is the default);
- ``Inverter``, ``ForceSuccess`` (failure_is_success), ``ForceFailure``
  (success_is_failure), ``Timeout`` (``msec``), ``RetryUntilSuccessful``
  (``num_attempts``), ``Repeat`` (``num_cycles``), ``KeepRunningUntilFailure``
  (success_is_running), and py_trees' own decorators by class name, as the
  export writes them (``RunningIsSuccess`` -> running_is_success, ...);
- ``SubTree`` -> a ``subtree:`` include of the ``<BehaviorTree>`` it names
  (kept under ``subtrees:``), each ``port="{entry}"`` a remap; without
  ``_autoremap="true"`` BehaviorTree.CPP gives the subtree a blackboard of
  its own, which rowpilot's one board can only match when every key the
  subtree uses is scope;
- a leaf is its registered type (``<FollowRow .../>`` or ``<Action
  ID="FollowRow"/>``; ``AlwaysSuccess`` / ``AlwaysFailure`` -> Success /
  Failure; a custom leaf by the import path its model's metadata names),
  ``port="{entry}"`` a port's key, other attributes its parameters, read as
  the parameter's type (``a;b`` a list, ``{a};{b}`` a list of keys);
- an entry ``go_home__counter`` is the key ``/go_home/counter``;
- the main tree's ``<SubTree>`` model in ``<TreeNodesModel>``: its ports with a
  ``default`` become ``initial:`` values, the others (and defaults of keys
  rowpilot does not know) ``keys:`` declarations.

Anything else (scripts and ``_skipIf``-style preconditions, a constant on a
SubTree port, a node type rowpilot has no equivalent of, an ``<include>``)
is one ``file:line:col: message`` error (:class:`FileError`).
"""

from __future__ import annotations

import re
import typing
import xml.parsers.expat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from rowpilot.core import keys as keymod
from rowpilot.core.vocabulary import type_name, type_problem
from rowpilot.core.yamlfile import FileError, Where, did_you_mean
from rowpilot.core.keys import KeyName
from rowpilot.trees.loader import DECORATORS
from rowpilot.trees.registry import LeafImportError, LeafType, builtin_leaf_types, import_leaf_type

CONTROLS = {"Sequence": ("sequence", True), "ReactiveSequence": ("sequence", False),
            "Fallback": ("selector", True), "ReactiveFallback": ("selector", False)}
BUILTIN_DECORATORS = {"Inverter": "inverter", "ForceSuccess": "failure_is_success", "ForceFailure": "success_is_failure",
                      "Timeout": "timeout", "RetryUntilSuccessful": "retry", "Repeat": "repeat",
                      "KeepRunningUntilFailure": "success_is_running"}
#: BehaviorTree.CPP's attribute -> the loader's parameter, for the decorators that have one.
DECORATOR_PARAMS = {"Timeout": ("msec", "duration", 0.001), "RetryUntilSuccessful": ("num_attempts", "attempts", 1),
                    "Repeat": ("num_cycles", "count", 1)}
#: py_trees' decorator classes as the export names them -> the loader's kind.
PY_TREES_DECORATORS = {spec.cls.__name__: kind for kind, spec in DECORATORS.items()
                       if spec.cls.__name__ not in ("Timeout",)}
LEAF_ALIASES = {"AlwaysSuccess": "Success", "AlwaysFailure": "Failure"}
#: BehaviorTree.CPP's scripting attributes: preconditions and postconditions run scripts rowpilot has none of.
SCRIPTED = ("_skipIf", "_successIf", "_failureIf", "_while", "_onSuccess", "_onFailure", "_post", "_onHalted")
IGNORED = ("_uid", "_fullpath", "_description")
_VECTOR = re.compile(r"^std::vector<(.+)>$")
_SWITCH = re.compile(r"^Switch([2-9])$")
_REF = re.compile(r"^\{([^{}]*)\}$")


@dataclass(frozen=True)
class _Scope:
    """The keys a subtree's body sees: the names its <SubTree>s remap, and whether its board is its own."""

    names: frozenset[str]
    private: bool  # BehaviorTree.CPP gave it a blackboard of its own (no _autoremap): only remapped names exist


@dataclass
class Elem:
    """An XML element with where it starts (expat's line and column)."""

    tag: str
    attrs: dict[str, str]
    where: Where
    children: list["Elem"] = field(default_factory=list)
    text: str = ""

    def get(self, name: str, default: str | None = None) -> str | None:
        return self.attrs.get(name, default)


def parse(path: Path, display: str) -> Elem:
    """The document's root element; a syntax error (or a DOCTYPE: no entities) is a FileError at its place."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise FileError(Where(display, 1, 1), "no such file") from None
    except OSError as exc:
        raise FileError(Where(display, 1, 1), f"cannot read: {exc.strerror}") from None
    parser = xml.parsers.expat.ParserCreate()
    stack: list[Elem] = []
    roots: list[Elem] = []

    def start(tag: str, attrs: dict[str, str]) -> None:
        e = Elem(tag, dict(attrs), Where(display, parser.CurrentLineNumber, parser.CurrentColumnNumber + 1))
        (stack[-1].children if stack else roots).append(e)
        stack.append(e)

    def end(tag: str) -> None:
        stack.pop()

    def text(data: str) -> None:
        if stack:
            stack[-1].text += data

    def doctype(*_: Any) -> None:
        raise FileError(Where(display, parser.CurrentLineNumber, parser.CurrentColumnNumber + 1),
                        "a DOCTYPE is not allowed (BehaviorTree.CPP XML has none; entities could expand without bound)")

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = text
    parser.StartDoctypeDeclHandler = doctype
    try:
        parser.Parse(data, True)
    except xml.parsers.expat.ExpatError as exc:
        raise FileError(Where(display, exc.lineno, exc.offset + 1), f"XML: {xml.parsers.expat.ErrorString(exc.code)}") from None
    if not roots:
        raise FileError(Where(display, 1, 1), "no XML element")
    return roots[0]


def entry_key(name: str) -> str:
    """The rowpilot key of a BehaviorTree.CPP entry name (``go_home__counter`` -> ``/go_home/counter``)."""
    return "/" + name.replace("__", "/")


class _Importer:
    def __init__(self, root: Elem, display: str) -> None:
        self.root = root
        self.display = display
        self.trees: dict[str, Elem] = {}
        self.models: dict[str, Elem] = {}
        self.leaf_types: dict[str, LeafType] = builtin_leaf_types()
        self.known_keys: set[str] = set(keymod.KEYS)
        self.key_values = {k: v.values for k, v in keymod.KEYS.items() if v.values}
        self.subtrees: dict[str, Any] = {}
        self.building: list[str] = []
        self.declared: dict[str, Any] = {}
        self.initial: dict[str, Any] = {}

    def fail(self, e: Elem, message: str) -> FileError:
        return FileError(e.where, message)

    # -- the document -------------------------------------------------------------------
    def document(self) -> dict[str, Any]:
        r = self.root
        if r.tag != "root":
            raise self.fail(r, f"a BehaviorTree.CPP file's element is <root>, not <{r.tag}>")
        fmt = r.get("BTCPP_format")
        if fmt is not None and fmt != "4":
            raise self.fail(r, f"BTCPP_format {fmt}: rowpilot reads format 4 (Groot2 converts older files)")
        for child in r.children:
            if child.tag == "BehaviorTree":
                tid = child.get("ID")
                if not tid:
                    raise self.fail(child, "a <BehaviorTree> needs an ID")
                if tid in self.trees:
                    raise self.fail(child, f"a second <BehaviorTree ID={tid!r}> (the first at line {self.trees[tid].where.line})")
                self.trees[tid] = child
            elif child.tag == "TreeNodesModel":
                for m in child.children:
                    if m.get("ID"):
                        self.models[m.get("ID")] = m  # type: ignore[index]
            elif child.tag == "include":
                raise self.fail(child, "<include> is not read: put the trees in one file (Groot2's project "
                                "'save as one file'), or import each and include them from a tree file")
            else:
                raise self.fail(child, f"<{child.tag}> has no place in <root>; it holds <BehaviorTree> and <TreeNodesModel>")
        if not self.trees:
            raise self.fail(r, "no <BehaviorTree> in the file")
        main = r.get("main_tree_to_execute")
        if main is None:
            if len(self.trees) > 1:
                raise self.fail(r, f"{len(self.trees)} <BehaviorTree>s and no main_tree_to_execute: name the main one")
            main = next(iter(self.trees))
        if main not in self.trees:
            raise self.fail(r, f"main_tree_to_execute {main!r} is not a <BehaviorTree>{did_you_mean(main, set(self.trees))}")
        self.main_model(main)
        self.building.append(main)
        tree = self.body(self.trees[main], _Scope(frozenset(), False))
        out: dict[str, Any] = {}
        if self.declared:
            out["keys"] = {k.lstrip("/"): doc for k, doc in self.declared.items()}
        if self.initial:
            out["initial"] = {k.lstrip("/"): v for k, v in self.initial.items()}
        out["tree"] = tree
        if self.subtrees:
            out["subtrees"] = self.subtrees
        return out

    def main_model(self, main: str) -> None:
        model = self.models.get(main)
        if model is None or model.tag != "SubTree":
            return
        for port in model.children:
            if port.tag not in ("input_port", "output_port", "inout_port"):
                continue
            name = port.get("name")
            if not name:
                raise self.fail(port, "a port needs a name")
            key = entry_key(name)
            if key not in keymod.KEYS:  # a key of the file's own (keys:): its description and values
                doc = (port.text or port.get("description") or "").strip()
                values = [_scalar(v, None) for v in (port.get("values") or "").split(";") if v != ""]
                self.declared[key] = {"doc": doc, "values": values} if values else doc
                if values:
                    self.key_values[key] = tuple(values)
                self.known_keys.add(key)
            if "default" in port.attrs:
                self.initial[key] = self.initial_value(port, key, port.attrs["default"])

    def initial_value(self, port: Elem, key: str, text: str) -> Any:
        declared = keymod.KEYS.get(key)
        typ = port.get("type", "")
        vector = _VECTOR.match(typ)
        if vector:  # a list, a;b;c
            item = {"int": int, "double": float, "float": float, "bool": bool, "std::string": str}.get(vector.group(1))
            return [_scalar(t, item) for t in text.split(";") if t != ""]
        scalar = declared.scalar if declared is not None else {"int": int, "double": float, "float": float, "bool": bool,
                                                               "std::string": str}.get(typ)
        value = _scalar(text, scalar)
        if scalar is not None and type_problem(value, scalar):
            raise self.fail(port, f"the default of {key} {type_problem(value, scalar)}")
        self.check_value(port, key, value)
        return value

    def check_value(self, e: Elem, key: str, value: Any) -> None:
        values = self.key_values.get(key)
        if values and value not in values:
            raise self.fail(e, f"{value!r} is not a value of {key} ({', '.join(map(str, values))})"
                            f"{did_you_mean(str(value), [str(v) for v in values])}")

    def body(self, bt: Elem, scope: "_Scope") -> dict[str, Any]:
        nodes = [c for c in bt.children]
        if len(nodes) != 1:
            raise self.fail(bt, f"<BehaviorTree ID={bt.get('ID')!r}> holds one root node, not {len(nodes)}")
        return self.node(nodes[0], scope)

    # -- nodes ----------------------------------------------------------------------------
    def node(self, e: Elem, scope: "_Scope") -> dict[str, Any]:
        for attr in e.attrs:
            if attr in SCRIPTED:
                raise self.fail(e, f"{attr}: BehaviorTree.CPP's scripted preconditions have no rowpilot equivalent; "
                                "write the condition as a node (a Check before it, in a sequence)")
        tag = e.tag
        if tag in ("Action", "Condition", "Control", "Decorator"):  # the old form, <Action ID="X"/>
            if not e.get("ID"):
                raise self.fail(e, f"<{tag}> needs an ID")
            tag = e.attrs["ID"]
        if tag in CONTROLS:
            kind, memory = CONTROLS[tag]
            self.only(e, ())
            return {kind: self.name(e, tag), "memory": memory, "children": self.children(e, scope)}
        if tag == "Parallel":
            return self.parallel(e, scope)
        if tag == "ParallelSuccessOnSelected":
            self.only(e, ("selected", "_synchronise"))
            children = self.children(e, scope)
            names = [n for n in (e.get("selected") or "").split(";") if n]
            if not names:
                raise self.fail(e, "ParallelSuccessOnSelected needs selected=\"child;names\"")
            return self.synchronise(e, {"parallel": self.name(e, tag), "policy": "success_on_selected", "selected": names,
                                        "children": children})
        m = _SWITCH.match(tag)
        if m:
            return self.switch(e, int(m.group(1)), scope)
        if tag in BUILTIN_DECORATORS or tag in PY_TREES_DECORATORS:
            return self.decorator(e, tag, scope)
        if tag == "SubTree":
            return self.subtree(e, scope)
        if tag == "Script" or tag == "ScriptCondition" or tag == "SetBlackboard":
            raise self.fail(e, f"<{tag}> runs BehaviorTree.CPP's scripting language, which rowpilot has no "
                            "equivalent of; write it as leaves (Set, Check)")
        return self.leaf(e, tag, scope)

    def only(self, e: Elem, allowed: tuple[str, ...]) -> None:
        for attr in e.attrs:
            if attr in ("name", "ID") or attr in IGNORED or attr in allowed:
                continue
            raise self.fail(e, f"{e.tag} has no attribute {attr!r}" + (f" (it takes {', '.join(allowed)})" if allowed else ""))

    def name(self, e: Elem, default: str) -> str:
        return e.get("name") or default

    def children(self, e: Elem, scope: "_Scope") -> list[dict[str, Any]]:
        if not e.children:
            raise self.fail(e, f"{e.tag} needs at least one child")
        return [self.node(c, scope) for c in e.children]

    def synchronise(self, e: Elem, out: dict[str, Any]) -> dict[str, Any]:
        """``_synchronise="false"`` (the export's): a parallel whose finished children tick again."""
        text = e.get("_synchronise")
        if text is not None:
            if text not in ("true", "false"):
                raise self.fail(e, f"_synchronise is true or false, not {text!r}")
            out["synchronise"] = text == "true"
        return out

    def parallel(self, e: Elem, scope: "_Scope") -> dict[str, Any]:
        self.only(e, ("success_count", "failure_count", "_synchronise"))
        children = self.children(e, scope)
        n = len(children)

        def count(attr: str, default: int) -> int:
            text = e.get(attr)
            if text is None:
                return default
            try:
                v = int(text)
            except ValueError:
                raise self.fail(e, f"{attr} is a whole number, not {text!r}") from None
            return n if v < 0 else v

        success, failure = count("success_count", n), count("failure_count", 1)
        if (success, failure) == (n, 1):
            policy = "success_on_all"
        elif (success, failure) == (1, n):
            policy = "success_on_one"
        else:
            raise self.fail(e, f"Parallel with success_count {success} and failure_count {failure} of {n} children has no "
                            f"py_trees policy: success_on_all is {n} and 1, success_on_one 1 and {n}")
        out = {"parallel": self.name(e, "Parallel"), "policy": policy, "children": children}
        if policy == "success_on_one":
            return out
        return self.synchronise(e, out)

    def switch(self, e: Elem, n: int, scope: "_Scope") -> dict[str, Any]:
        self.only(e, ("variable", *(f"case_{i}" for i in range(1, n + 1))))
        var = e.get("variable")
        if var is None or not _REF.match(var):
            raise self.fail(e, f"Switch{n} needs variable=\"{{key}}\", the key whose value picks the case")
        key = self.key(e, var, scope)
        if len(e.children) != n + 1:
            raise self.fail(e, f"Switch{n} has {n} cases and a default: {n + 1} children, not {len(e.children)}")
        cases: dict[Any, Any] = {}
        for i in range(1, n + 1):
            text = e.get(f"case_{i}")
            if text is None:
                raise self.fail(e, f"Switch{n} needs case_{i}")
            value = _scalar(text, None)
            self.check_value(e, key, value)
            cases[value] = self.node(e.children[i - 1], scope)
        return {"switch": self.name(e, f"Switch{n}"), "key": key.lstrip("/"), "cases": cases,
                "default": self.node(e.children[-1], scope)}

    def decorator(self, e: Elem, tag: str, scope: "_Scope") -> dict[str, Any]:
        kind = BUILTIN_DECORATORS.get(tag) or PY_TREES_DECORATORS[tag]
        spec = DECORATORS[kind]
        if len(e.children) != 1:
            raise self.fail(e, f"{tag} decorates one child, not {len(e.children)}")
        out: dict[str, Any] = {kind: self.name(e, tag)}
        if tag in DECORATOR_PARAMS:
            attr, param, scale = DECORATOR_PARAMS[tag]
            self.only(e, (attr,))
            text = e.get(attr)
            if text is None:
                raise self.fail(e, f"{tag} needs {attr}")
            try:
                number = float(text) if scale != 1 else int(text)
            except ValueError:
                raise self.fail(e, f"{attr} of {tag} is a number, not {text!r}") from None
            out[param] = round(number * scale, 6) if scale != 1 else number
        elif kind == "eternal_guard":
            raise self.fail(e, "EternalGuard's condition is code the XML cannot carry: write it in the tree file")
        else:
            params = [p for p in spec.params if p != "condition"]
            self.only(e, tuple(params))
            for p in params:
                if p not in e.attrs:
                    raise self.fail(e, f"{tag} needs {p}")
                text = e.attrs[p]
                if _REF.match(text):
                    out[p] = self.key(e, text, scope).lstrip("/")
                else:
                    out[p] = _scalar(text, spec.params[p])
        out["child"] = self.node(e.children[0], scope)
        return out

    def subtree(self, e: Elem, scope: "_Scope") -> dict[str, Any]:
        tid = e.get("ID")
        if not tid:
            raise self.fail(e, "a <SubTree> needs the ID of a <BehaviorTree>")
        if tid not in self.trees:
            raise self.fail(e, f"no <BehaviorTree ID={tid!r}>{did_you_mean(tid, set(self.trees))}")
        if e.children:
            raise self.fail(e, "a <SubTree> has no children: its body is the <BehaviorTree> it names")
        auto = (e.get("_autoremap") or "false").strip().lower() in ("true", "1")
        remap: dict[str, str] = {}
        for attr, value in e.attrs.items():
            if attr in ("ID", "name", "_autoremap") or attr in IGNORED:
                continue
            if attr.startswith("_"):
                raise self.fail(e, f"{attr} is not read on a <SubTree>")
            if value == "{=}":
                value = "{" + attr + "}"
            if not _REF.match(value):
                raise self.fail(e, f"SubTree port {attr}={value!r} is a constant; rowpilot's subtrees share one "
                                "blackboard and take keys only ({entry})")
            inner = entry_key(attr)
            remap[inner.lstrip("/")] = self.key(e, value, scope).lstrip("/")
        if tid in self.building:
            raise self.fail(e, f"subtree cycle: {' -> '.join([*self.building, tid])}")
        self.building.append(tid)
        try:
            own = frozenset("/" + k for k in remap)
            inner = _Scope(scope.names | own, scope.private) if auto else _Scope(own, True)
            body = self.body(self.trees[tid], inner)
        finally:
            self.building.pop()
        if tid in self.subtrees and self.subtrees[tid] != body:
            raise self.fail(e, f"<BehaviorTree ID={tid!r}> reads differently here than where it was first used")
        self.subtrees[tid] = body
        out: dict[str, Any] = {"subtree": tid}
        if e.get("name"):
            out["name"] = e.attrs["name"]
        if remap:
            out["remap"] = remap
        return out

    def key(self, e: Elem, ref: str, scope: "_Scope") -> str:
        m = _REF.match(ref)
        assert m is not None
        name = m.group(1)
        if not name:
            raise self.fail(e, "an empty {} names no key")
        key = entry_key(name)
        self.visible(e, key, scope, f"{{{name}}}")
        return key

    def visible(self, e: Elem, key: str, scope: "_Scope", what: str) -> None:
        """A key a node uses must be remapped into a private subtree, and known (or remapped) anywhere."""
        if key in scope.names:
            return  # a name the enclosing <SubTree> remaps: the loader's subtree remap resolves it
        if scope.private:
            raise self.fail(e, f"{what} ({key}) is private to this subtree in BehaviorTree.CPP (its <SubTree> has no "
                            "_autoremap=\"true\" and does not remap it), and rowpilot has one blackboard: remap it "
                            "on the <SubTree>, or set _autoremap=\"true\"")
        if key not in self.known_keys:
            raise self.fail(e, f"unknown blackboard key {key!r} ({what})"
                            f"{did_you_mean(key, self.known_keys)}; declare it in the main tree's <SubTree> model")

    def leaf(self, e: Elem, tag: str, scope: "_Scope") -> dict[str, Any]:
        tag = LEAF_ALIASES.get(tag, tag)
        lt = self.leaf_types.get(tag)
        if lt is None:
            lt = self.custom(e, tag)
        if e.children:
            raise self.fail(e, f"{tag} is a leaf: it has no children")
        out: dict[str, Any] = {"leaf": lt.name}
        if e.get("name") is not None:
            out["name"] = e.attrs["name"]
        remap: dict[str, str] = {}
        for attr, text in e.attrs.items():
            if attr in ("name", "ID") or attr in IGNORED:
                continue
            if attr in lt.ports and (attr not in lt.params or _REF.match(text) or text == "{=}"):
                if text == "{=}":
                    text = "{" + attr + "}"
                if not _REF.match(text):
                    raise self.fail(e, f"port {attr} of {tag} is a blackboard key, written {{entry}}; "
                                    f"not the constant {text!r}")
                key = self.key(e, text, scope)
                default = lt.ports.get(attr) or ""
                if key != ("/" + default.lstrip("/") if default else ""):  # the port's own key needs no remap
                    remap[attr] = key.lstrip("/")
                continue
            if attr not in lt.params:
                allowed = sorted({*lt.ports, *lt.params})
                raise self.fail(e, f"{tag} has no port or parameter {attr!r}{did_you_mean(attr, allowed)}; "
                                f"it has {', '.join(allowed) or 'none'}")
            out[attr] = self.param(e, lt, attr, text, scope)
        for pname, p in lt.params.items():
            if p.required and pname not in out:
                raise self.fail(e, f"{tag} needs {pname} ({p.doc or type_name(p.annotation)})")
        for pname, target in [*lt.value_writes.items(), *lt.value_compares.items()]:
            key_name = remap.get(target) if target in lt.ports else out.get(target)
            if isinstance(key_name, str) and pname in out and out.get("op", "==") in ("==", "!="):
                self.check_value(e, "/" + key_name.lstrip("/"), out[pname])
        if scope.private:  # the keys the leaf uses without naming them: its ports' and key parameters' defaults
            for port, default in lt.ports.items():
                if default and port not in remap and port not in e.attrs:
                    self.visible(e, "/" + default.lstrip("/"), scope, f"port {port}'s key by default")
            for pname, p in lt.params.items():
                if pname not in out and not p.required and _is_key_type(p.annotation) and p.default:
                    for k in (p.default if isinstance(p.default, list) else [p.default]):
                        self.visible(e, "/" + str(k).lstrip("/"), scope, f"{pname}'s key by default")
        if remap:
            out["remap"] = remap
        return out

    def custom(self, e: Elem, tag: str) -> LeafType:
        model = self.models.get(tag)
        python = None
        if model is not None:
            for meta in (m for f in model.children if f.tag == "MetadataFields" for m in f.children):
                python = meta.get("python") or python
        if python is None:
            known = set(self.leaf_types) | set(CONTROLS) | set(BUILTIN_DECORATORS) | set(PY_TREES_DECORATORS) | {"SubTree", "Parallel"}
            raise self.fail(e, f"no rowpilot node type {tag!r}{did_you_mean(tag, known)}; a custom leaf's model names "
                            "its class: <MetadataFields><Metadata python=\"package.module:Class\"/></MetadataFields>")
        try:
            lt = import_leaf_type(python, search=(str(Path(self.display).parent),))
        except LeafImportError as exc:
            raise self.fail(e, str(exc)) from None
        self.leaf_types[tag] = lt
        return lt

    def param(self, e: Elem, lt: LeafType, pname: str, text: str, scope: "_Scope") -> Any:
        annotation = lt.params[pname].annotation
        if _is_key_type(annotation):
            refs = [t for t in text.split(";") if t]
            for r in refs:
                if not _REF.match(r):
                    raise self.fail(e, f"{pname} of {lt.name} names a key, written {{entry}}, not {r!r}")
            keys = [self.key(e, r, scope).lstrip("/") for r in refs]
            return keys if typing.get_origin(annotation) is list else keys[0]
        value = _typed(text, annotation)
        problem = type_problem(value, annotation)
        if problem:
            raise self.fail(e, f"{pname} of {lt.name} {problem}")
        return value


def _is_key_type(annotation: Any) -> bool:
    """A parameter naming a key (a list of keys, an optional key: AnyFlag's flags_key), as the loader resolves them."""
    args = typing.get_args(annotation)
    return (annotation is KeyName or (typing.get_origin(annotation) is list and args == (KeyName,))
            or (bool(args) and set(args) == {KeyName, type(None)}))


def _scalar(text: str, scalar: Any) -> Any:
    """A literal as the export writes it: true/false, numbers, else the text."""
    if scalar is str:
        return text
    if text in ("true", "false"):
        return text == "true"
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text


def _typed(text: str, annotation: Any) -> Any:
    """An attribute read as the parameter's type: ``a;b`` a list, numbers and true/false as such."""
    import types

    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin in (typing.Union, types.UnionType):
        inner = [a for a in args if a is not type(None)]
        if text in ("", "null", "None") and type(None) in args:
            return None
        for a in inner:
            v = _typed(text, a)
            if type_problem(v, a) is None:
                return v
        return _typed(text, inner[0]) if inner else text
    if origin in (list, tuple):
        item = args[0] if args else Any
        return [_typed(t, item) for t in text.split(";") if t != ""]
    if annotation is str or origin is typing.Literal and all(isinstance(a, str) for a in args):
        return text
    if annotation is float:
        try:
            return float(text)
        except ValueError:
            return text
    if annotation is int:
        try:
            return int(text)
        except ValueError:
            return text
    if annotation is bool:
        return {"true": True, "false": False}.get(text, text)
    return _scalar(text, None)


def import_tree(path: str | Path, display: str | None = None) -> dict[str, Any]:
    """The tree file's content (a mapping) of a BehaviorTree.CPP v4 XML file; FileError at the first problem."""
    name = display or str(path)
    return _Importer(parse(Path(path), name), name).document()


def to_yaml(data: dict[str, Any], source: str) -> str:
    """The tree file's text, as ``rowpilot import`` writes it."""

    class Dumper(yaml.SafeDumper):
        pass

    def str_presenter(dumper: yaml.SafeDumper, value: str) -> Any:
        return dumper.represent_scalar("tag:yaml.org,2002:str", value)

    Dumper.add_representer(str, str_presenter)
    text = yaml.dump(data, Dumper=Dumper, sort_keys=False, allow_unicode=True, width=120, default_flow_style=False)
    return f"# Imported from {source} by 'rowpilot import' (BehaviorTree.CPP v4 XML).\n" + text


__all__ = ["import_tree", "to_yaml", "entry_key", "parse"]
