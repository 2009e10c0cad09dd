"""``rowpilot export TREE --format btcpp [-o FILE]``: a tree file as BehaviorTree.CPP v4 XML (for Groot2)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rowpilot.trees import load_tree


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "export",
        help="write a tree as BehaviorTree.CPP v4 XML, which Groot2 opens",
        description="Write TREE, its subtrees and the models of its leaves as BehaviorTree.CPP v4 XML. "
        "Example: rowpilot export trees/mission.yaml -o mission.xml",
    )
    p.add_argument("tree", type=Path, metavar="TREE")
    p.add_argument("--format", choices=["btcpp"], default="btcpp", help="the XML dialect (BehaviorTree.CPP 4)")
    p.add_argument("--output", "-o", type=Path, help="write to a file instead of standard output")
    p.add_argument("--uids", action="store_true", help="add _uid and _fullpath, as a Groot2 monitor serves it")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from rowpilot.trees.btcpp import export

    xml = export(load_tree(args.tree), metadata=args.uids).xml
    if args.output:
        args.output.write_text(xml, encoding="utf-8")
    else:
        sys.stdout.write(xml)
    return 0
