"""``rowpilot validate``, ``show`` and ``schema``: tree files without running them."""

from __future__ import annotations

import argparse
import importlib
import inspect
import json
import os
import shutil
import sys
from pathlib import Path

import py_trees

from rowpilot.core import keys
from rowpilot.app.commands import UsageError
from rowpilot.trees import LoadedTree, load_tree
from rowpilot.trees.registry import LeafImportError, LeafType, import_leaf_type
from rowpilot.trees.schema import tree_schema
from rowpilot.core.yamlfile import FileError


def register_validate(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("validate", help="check tree files; print file:line:col for each error",
                       description="Build each tree file without running it and report every error, one "
                                   "file:line:col line each (exit status 2), and every warning (exit status 0).",
                       epilog="example: rowpilot validate trees/*.yaml")
    p.add_argument("trees", type=Path, nargs="+", metavar="TREE")
    p.set_defaults(func=validate)


def register_show(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("show", help="draw a tree file as py_trees draws it",
                       description="Draw a tree file: as text (py_trees' display), or as a Graphviz picture.",
                       epilog="example: rowpilot show trees/picking.yaml --params; "
                              "rowpilot show trees/mission.yaml --format svg -o mission.svg")
    p.add_argument("tree", type=Path, metavar="TREE")
    p.add_argument("--ascii", action="store_true", help="ASCII instead of unicode")
    p.add_argument("--params", action="store_true", help="each node's parameters and the keys its ports use")
    p.add_argument("--format", choices=("text", "dot", "svg", "png"), default="text",
                   help="text (default), or a py_trees dot graph; svg and png need Graphviz's dot program")
    p.add_argument("--output", "-o", type=Path, help="write to a file (needed for png)")
    p.set_defaults(func=show)


def register_schema(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("schema", help="print the JSON Schema of tree files (for editors)",
                       description="The JSON Schema (draft 2020-12) of tree files, generated from the registered "
                                   "leaves and their parameters, for a YAML language server.",
                       epilog="example: rowpilot schema --leaves my_pkg.leaves -o tree.schema.json")
    p.add_argument("--output", "-o", type=Path, help="write to a file instead of standard output")
    p.add_argument("--leaves", action="append", default=[], metavar="MODULE",
                   help="also describe the py_trees Behaviour classes of this module (repeatable), "
                        "named in trees as MODULE:Class")
    p.add_argument("--sweep", action="store_true", help="the schema of sweep spec files instead (rowpilot sweep)")
    p.set_defaults(func=schema)


def register_keys(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("keys", help="list every blackboard key (a Markdown table)",
                       description="Every blackboard key declared in core/keys.py: its value and meaning "
                                   "(docs/reference/keys.md is this output).",
                       epilog="example: rowpilot keys > keys.md")
    p.set_defaults(func=lambda args: print(keys.markdown_table()))


def validate(args: argparse.Namespace) -> int:
    status = 0
    for path in args.trees:
        try:
            loaded = load_tree(path, collect=True)  # every error of the file, one line each
        except FileError as exc:
            print(exc, file=sys.stderr)
            status = 2
            continue
        for warning in loaded.warnings:
            print(warning, file=sys.stderr)
        nodes = sum(1 for _ in loaded.root.iterate())
        print(f"{path}: ok ({nodes} nodes, {len(loaded.files)} files)")
    return status


def show(args: argparse.Namespace) -> int:
    loaded = load_tree(args.tree)
    if args.format == "text":
        if args.params:
            text = draw_with_params(loaded, ascii_only=args.ascii)
        else:
            draw = py_trees.display.ascii_tree if args.ascii else py_trees.display.unicode_tree
            text = draw(loaded.root)
        return _emit(text.rstrip("\n") + "\n", args.output)
    graph = py_trees.display.dot_tree(loaded.root, with_blackboard_variables=args.params)
    if args.format == "dot":
        return _emit(graph.to_string(), args.output)
    if shutil.which("dot") is None:
        raise UsageError(f"--format {args.format} needs Graphviz's dot program (Debian: apt install graphviz); "
                         "--format dot writes the graph text without it")
    if args.format == "png" and args.output is None:
        raise UsageError("--format png writes a binary picture: give --output FILE")
    data = graph.create(format=args.format)
    if args.output is None:
        sys.stdout.write(data.decode("utf-8"))
    else:
        args.output.write_bytes(data)
    return 0


def _emit(text: str, output: Path | None) -> int:
    if output is None:
        sys.stdout.write(text)
    else:
        output.write_text(text, encoding="utf-8")
    return 0


def _value(v: object) -> str:
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return str(v)


def _symbol(node: py_trees.behaviour.Behaviour, symbols: dict) -> str:
    """py_trees' display symbol for a node (as ``py_trees.display`` picks it)."""
    c = py_trees.composites
    if isinstance(node, c.Sequence):
        return symbols["sequence_with_memory" if node.memory else "sequence_without_memory"]
    if isinstance(node, c.Selector):
        return symbols["selector_with_memory" if node.memory else "selector_without_memory"]
    if isinstance(node, c.Parallel):
        return symbols["parallel"]
    if isinstance(node, py_trees.decorators.Decorator):
        return symbols["decorator"]
    return symbols["behaviour"]


def draw_with_params(loaded: LoadedTree, ascii_only: bool = False) -> str:
    """The tree as py_trees draws it, each node followed by its parameters and its ports' keys; then what each
    leaf type's parameters and ports mean, and the robot model the leaves were given."""
    symbols = py_trees.display.ascii_symbols if ascii_only else py_trees.display.unicode_symbols
    lines: list[str] = []

    def walk(node: py_trees.behaviour.Behaviour, depth: int) -> None:
        symbol = _symbol(node, symbols)
        text = f"{'    ' * depth}{symbol} {node.name}"
        details = loaded.details.get(node.id)
        if details is not None:
            parts = [f"{k}={_value(v)}" for k, v in details.params.items() if v is not None]
            arrows = {"read": symbols["left_arrow"], "write": symbols["right_arrow"]}  # reads from / writes to
            parts += [f"{port}{arrows.get(details.access.get(port, ''), '=')}{key}" for port, key in details.ports.items()]
            if details.type not in (node.name,):
                parts.insert(0, f"({details.type})")
            text += "  " + "  ".join(parts) if parts else ""
        lines.append(text)
        for child in node.children:
            walk(child, depth + 1)

    walk(loaded.root, 0)
    return "\n".join(lines + _legend(loaded))


def _legend(loaded: LoadedTree) -> list[str]:
    """What the leaf types of the tree take and touch, in words; the robot model if a leaf reads it."""
    types: dict[str, LeafType] = {}
    for node in loaded.root.iterate():
        origin = getattr(node, "rowpilot_leaf", None)
        if origin is not None and origin.type not in types and (origin.leaf_type.params or origin.leaf_type.ports):
            types[origin.type] = origin.leaf_type
    out = ["", "parameters and ports:"]
    for name in sorted(types):
        lt = types[name]
        out.append(f"  {name}: {lt.summary}")
        out += [f"    {p}: {param.doc or '(undescribed)'}" for p, param in lt.params.items()]
        out += [f"    port {p} ({lt.port_access[p]}s {key or '-'}): {lt.port_docs.get(p) or '(undescribed)'}"
                for p, key in lt.ports.items()]
    if any(lt.takes_robot for lt in types.values()):
        from rowpilot.estimation.robot import describe_fields

        model = loaded.robot
        out += ["", "robot: (the mission's model of the robot; a tree's robot: section changes it)"]
        for dotted, _, doc, unit in describe_fields():
            value: object = model
            for part in dotted.split("."):
                value = getattr(value, part)
            shown = "null" if value is None else _value(value)
            out.append(f"  {dotted} = {shown}{f' {unit}' if unit else ''}: {doc}")
    return out


def schema(args: argparse.Namespace) -> int:
    if getattr(args, "sweep", False):
        from rowpilot.app.sweep.schema import sweep_schema

        text = json.dumps(sweep_schema(), indent=2)
    else:
        text = json.dumps(tree_schema(leaves_of_modules(args.leaves)), indent=2)
    if args.output:
        args.output.write_text(text + "\n", encoding="utf-8")
    else:
        print(text)
    return 0


def leaves_of_modules(modules: list[str]) -> dict[str, LeafType]:
    """The py_trees Behaviour classes defined in each module, as leaf types named ``module:Class``."""
    out: dict[str, LeafType] = {}
    for name in modules:
        added = os.getcwd() not in sys.path
        if added:
            sys.path.insert(0, os.getcwd())  # as a tree's import paths resolve: the current folder too
        try:
            module = importlib.import_module(name)
        except Exception as exc:  # noqa: BLE001 - the user's module: say what failed
            raise UsageError(f"--leaves {name}: cannot import it: {type(exc).__name__}: {exc}") from None
        finally:
            if added:
                sys.path.remove(os.getcwd())
        classes = [n for n, v in vars(module).items() if inspect.isclass(v) and v.__module__ == module.__name__
                   and issubclass(v, py_trees.behaviour.Behaviour) and not inspect.isabstract(v)]
        if not classes:
            raise UsageError(f"--leaves {name}: the module defines no py_trees Behaviour class")
        for cls in classes:
            try:
                out[f"{name}:{cls}"] = import_leaf_type(f"{name}:{cls}")
            except LeafImportError as exc:
                raise UsageError(f"--leaves {name}: {exc}") from None
    return out
