"""The JSON Schema of tree files, generated from the registered leaves and their parameters.

Point a YAML language server at it (README, "Editor support") to complete
and check tree files while typing.
"""

from __future__ import annotations

from typing import Any

from rowpilot.core import vocabulary
from rowpilot.core import keys
from rowpilot.behaviours.blackboard import OPERATORS
from rowpilot.trees.loader import COMPOSITES, DECORATORS, PARALLEL_POLICIES, TRANSITIONS
from rowpilot.trees.registry import LeafType, builtin_leaf_types
from rowpilot.trees.robot_file import robot_schema

SCHEMA_ID = "https://rowpilot.invalid/tree.schema.json"


def json_type(annotation: Any) -> dict[str, Any]:
    return vocabulary.json_type(annotation, sorted(keys.KEYS))


def _leaf_schema(lt: LeafType) -> dict[str, Any]:
    props: dict[str, Any] = {
        "leaf": {"const": lt.name, "description": lt.summary},
        "name": {"type": "string", "description": "the node's name in displays"},
    }
    if lt.ports:
        props["remap"] = {
            "type": "object",
            "description": "ports to blackboard keys",
            "properties": {p: {"type": "string", "description": _port_text(lt, p, k)} for p, k in lt.ports.items()},
            "additionalProperties": False,
        }
    for name, param in lt.params.items():
        s = json_type(param.annotation)
        if param.doc:
            s["description"] = param.doc
        if not param.required and param.default is not None and not callable(param.default):
            s["default"] = param.default
        props[name] = s
    required = ["leaf"] + [n for n, p in lt.params.items() if p.required]
    return {"type": "object", "properties": props, "required": required, "additionalProperties": False,
            "description": lt.summary}


def _port_text(lt: LeafType, port: str, key: str) -> str:
    """'reads /scan/points: the scan points, robot frame, m' (the access, the default key, what it means)."""
    doc = lt.port_docs.get(port, "")
    return f"{lt.port_access[port]}s {key or '(no default)'}" + (f": {doc}" if doc else "")


def tree_schema(extra_leaves: dict[str, LeafType] | None = None) -> dict[str, Any]:
    """The schema of tree files: rowpilot's leaves, and ``extra_leaves`` (custom ones, by import path)."""
    node_ref = {"$ref": "#/$defs/node"}
    defs: dict[str, Any] = {}
    for kind in COMPOSITES:
        props: dict[str, Any] = {kind: {"type": ["string", "null"], "description": f"the {kind}'s name"},
                                 "children": {"type": "array", "items": node_ref, "minItems": 1}}
        if kind == "parallel":
            props["policy"] = {"enum": list(PARALLEL_POLICIES), "default": "success_on_all"}
            props["synchronise"] = {"type": "boolean", "default": True}
            props["selected"] = {"type": "array", "items": {"type": "string"}}
        else:
            props["memory"] = {"type": "boolean", "default": False,
                               "description": "resume from the running child (py_trees memory)"}
        defs[kind] = {"type": "object", "properties": props, "required": [kind, "children"], "additionalProperties": False}
    for kind, spec in DECORATORS.items():
        props = {kind: {"type": ["string", "null"], "description": spec.doc}, "child": node_ref}
        for param, annotation in spec.params.items():
            if param == "condition":
                props[param] = {"type": "object", "properties": {"key": {"type": "string"}, "op": {"enum": list(OPERATORS)},
                                "value": {}}, "required": ["key", "value"], "additionalProperties": False}
            else:
                props[param] = json_type(annotation)
        defs[kind] = {"type": "object", "properties": props, "required": [kind, "child", *spec.params],
                      "additionalProperties": False}
    leaf_types = {**builtin_leaf_types(), **(extra_leaves or {})}
    leaf_refs = []
    for name, lt in leaf_types.items():
        defs[f"leaf_{name}"] = _leaf_schema(lt)
        leaf_refs.append({"if": {"properties": {"leaf": {"const": name}}, "required": ["leaf"]},
                          "then": {"$ref": f"#/$defs/leaf_{name}"}})
    defs["leaf"] = {
        "type": "object",
        "properties": {"leaf": {"anyOf": [{"enum": list(leaf_types)},
                                          {"type": "string", "pattern": r"^[\w.]+:\w+$", "description": "package.module:Class"}]}},
        "required": ["leaf"],
        "allOf": leaf_refs,
    }
    defs["subtree"] = {
        "type": "object",
        "properties": {"subtree": {"type": "string", "description": "a file (x.yaml, relative) or a name under subtrees"},
                       "name": {"type": "string"},
                       "remap": {"type": "object", "additionalProperties": {"type": "string"},
                                 "description": "keys used inside -> keys outside"}},
        "required": ["subtree"],
        "additionalProperties": False,
    }
    case_body = {"anyOf": [node_ref, {"type": "array", "items": node_ref, "minItems": 1}],
                 "description": "a node, or a list of nodes run in order"}
    defs["switch"] = {
        "type": "object",
        "description": "a state machine: the case whose value the key holds runs (BehaviorTree.CPP's SwitchN)",
        "properties": {"switch": {"type": ["string", "null"], "description": "the switch's name"},
                       "key": {"type": "string", "description": "the blackboard key whose value picks the case"},
                       "cases": {"type": "object", "additionalProperties": case_body, "minProperties": 1},
                       "default": case_body},
        "required": ["switch", "key", "cases"],
        "additionalProperties": False,
    }
    for kind in TRANSITIONS:
        defs[kind] = {
            "type": "object",
            "description": f"{kind} the condition holds, run 'do' then go to state 'goto' of the enclosing switch",
            "properties": {kind: node_ref, "do": case_body, "name": {"type": "string"},
                           "goto": {"type": ["string", "integer"], "description": "a case of the enclosing switch"}},
            "required": [kind],
            "anyOf": [{"required": ["do"]}, {"required": ["goto"]}],
            "additionalProperties": False,
        }
    defs["goto"] = {
        "type": "object",
        "description": "go to this state of the enclosing switch (the next tick runs that case)",
        "properties": {"goto": {"type": ["string", "integer"]}, "name": {"type": "string"}},
        "required": ["goto"],
        "additionalProperties": False,
    }
    # Dispatched on the kind key (if/then), so each node is checked against one definition: a oneOf
    # over the kinds re-validated every subtree once per kind (9.8 s for go_home.yaml).
    node_kinds = [*COMPOSITES, "switch", *TRANSITIONS, *DECORATORS, "leaf", "subtree"]
    dispatch: list[dict[str, Any]] = [
        {"if": {"required": [kind]}, "then": {"$ref": f"#/$defs/{kind}"}} for kind in node_kinds
    ]
    dispatch.append({"if": {"required": ["goto"], "not": {"anyOf": [{"required": [k]} for k in TRANSITIONS]}},
                     "then": {"$ref": "#/$defs/goto"}})
    defs["node"] = {
        "type": "object",
        "anyOf": [{"required": [kind]} for kind in (*node_kinds, "goto")],
        "allOf": dispatch,
    }
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": SCHEMA_ID,
        "title": "rowpilot tree file",
        "type": "object",
        "properties": {
            "tree": node_ref,
            "subtrees": {"type": "object", "additionalProperties": node_ref},
            "initial": {"type": "object", "description": "blackboard values before the first tick"},
            "robot": robot_schema(),
            "keys": {"type": "object",
                     "additionalProperties": {"anyOf": [
                         {"type": "string"},
                         {"type": "object", "properties": {
                             "doc": {"type": "string"},
                             "values": {"type": "array", "minItems": 1, "items": {"type": ["string", "integer"]},
                                        "description": "the only values the key may hold (a state key)"},
                             "noisy": {"type": "boolean", "description": "it changes nearly every tick (displays "
                                                                           "of what changed leave it out)"}},
                          "additionalProperties": False}]},
                     "description": "blackboard keys of custom leaves: name -> description, or {doc, values}"},
        },
        "required": ["tree"],
        "additionalProperties": False,
        "$defs": defs,
    }
