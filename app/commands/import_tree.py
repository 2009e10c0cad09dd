"""``rowpilot import TREE.xml [-o TREE.yaml]``: BehaviorTree.CPP v4 XML (as Groot2 saves it) as a rowpilot tree file.

The mapping is ``export``'s the other way (trees/btcpp_import.py); what has
no rowpilot equivalent is one ``file:line:col: message`` (exit 2). The
tree file written is loaded back before the command ends, so what it
writes is a tree ``rowpilot sim --tree`` takes.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

from rowpilot.app.errors import UsageError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "import",
        help="read BehaviorTree.CPP v4 XML (as Groot2 saves it) into a tree file",
        description="Read a BehaviorTree.CPP v4 XML file (Groot2's) and write it as a rowpilot tree file. "
                    "Example: rowpilot import mission.xml -o mission.yaml",
    )
    p.add_argument("xml", type=Path, metavar="TREE.xml")
    p.add_argument("--output", "-o", type=Path, metavar="TREE.yaml", help="write here (default: standard output)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from rowpilot.core.yamlfile import FileError
    from rowpilot.trees import load_tree
    from rowpilot.trees.btcpp_import import import_tree, to_yaml

    text = to_yaml(import_tree(args.xml), args.xml.name)
    # Loaded back from beside where it goes (custom leaves are found from the tree file's folder).
    folder = (args.output.parent if args.output else Path.cwd()).resolve()
    try:
        fd, tmp = tempfile.mkstemp(prefix=".rowpilot-import-", suffix=".yaml", dir=folder)
    except OSError as exc:
        raise UsageError(f"{folder}: cannot write: {exc.strerror}") from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        try:
            load_tree(tmp)
        except FileError as exc:
            raise UsageError(f"{args.xml}: the imported tree does not load: {exc.message} "
                             f"(line {exc.where.line} of the tree file written)") from None
        if args.output is None:
            sys.stdout.write(text)
        else:
            os.replace(tmp, args.output)
            tmp = ""
    finally:
        if tmp:
            os.unlink(tmp)
    return 0
