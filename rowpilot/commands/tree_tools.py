"""``rowpilot validate``, ``show`` and ``schema``: tree files without running them."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import py_trees

from rowpilot.behaviours import keys
from rowpilot.trees import load_tree
from rowpilot.trees.schema import tree_schema
from rowpilot.yamlfile import FileError


def register_validate(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("validate", help="check tree files; print file:line:col for each error")
    p.add_argument("trees", type=Path, nargs="+", metavar="TREE")
    p.set_defaults(func=validate)


def register_show(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("show", help="draw a tree file as py_trees draws it")
    p.add_argument("tree", type=Path, metavar="TREE")
    p.add_argument("--ascii", action="store_true", help="ASCII instead of unicode")
    p.set_defaults(func=show)


def register_schema(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("schema", help="print the JSON Schema of tree files (for editors)")
    p.add_argument("--output", "-o", type=Path, help="write to a file instead of standard output")
    p.add_argument("--sweep", action="store_true", help="the schema of sweep spec files instead (rowpilot sweep)")
    p.set_defaults(func=schema)


def register_keys(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("keys", help="list every blackboard key (a Markdown table)")
    p.set_defaults(func=lambda args: print(keys.markdown_table()))


def validate(args: argparse.Namespace) -> int:
    status = 0
    for path in args.trees:
        try:
            loaded = load_tree(path)
        except FileError as exc:
            print(exc, file=sys.stderr)
            status = 2
            continue
        nodes = sum(1 for _ in loaded.root.iterate())
        print(f"{path}: ok ({nodes} nodes, {len(loaded.files)} files)")
    return status


def show(args: argparse.Namespace) -> int:
    root = load_tree(args.tree).root
    draw = py_trees.display.ascii_tree if args.ascii else py_trees.display.unicode_tree
    print(draw(root))
    return 0


def schema(args: argparse.Namespace) -> int:
    if getattr(args, "sweep", False):
        from rowpilot.sweep.schema import sweep_schema

        text = json.dumps(sweep_schema(), indent=2)
    else:
        text = json.dumps(tree_schema(), indent=2)
    if args.output:
        args.output.write_text(text + "\n", encoding="utf-8")
    else:
        print(text)
    return 0
