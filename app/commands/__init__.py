"""Subcommands. Each is registered by a function of its module that adds its parser and sets ``func``.

These are the only modules that bind sources and sinks to a tree, so the
only ones that import behaviours, trees, hardware and sim together. They are
imported only when their command is named: ``rowpilot --help`` lists
:data:`COMMANDS` without importing numpy, py_trees or a serial driver.
"""

from __future__ import annotations

import argparse
import importlib

from rowpilot.app.errors import UsageError

__all__ = ["COMMANDS", "UsageError", "register"]


#: name -> (module, register function, one-line help), in the order ``--help`` lists them.
COMMANDS: dict[str, tuple[str, str, str]] = {
    "sim": ("rowpilot.app.commands.sim", "register", "drive the simulated robot through a strawberry field with a tree"),
    "run": ("rowpilot.app.commands.run", "register", "drive the real robot over serial ports with a tree"),
    "replay": ("rowpilot.app.commands.replay", "register", "run a tree over a recorded capture and write its trace"),
    "validate": ("rowpilot.app.commands.tree_tools", "register_validate", "check tree files; print file:line:col for each error"),
    "show": ("rowpilot.app.commands.tree_tools", "register_show", "draw a tree file as py_trees draws it"),
    "schema": ("rowpilot.app.commands.tree_tools", "register_schema", "print the JSON Schema of tree files (for editors)"),
    "keys": ("rowpilot.app.commands.tree_tools", "register_keys", "list every blackboard key (a Markdown table)"),
    "export": ("rowpilot.app.commands.export", "register", "write a tree as BehaviorTree.CPP v4 XML, which Groot2 opens"),
    "sweep": ("rowpilot.app.commands.sweep", "register", "run fields x trees x seeds x parameters in the simulator on Dask"),
    "test": ("rowpilot.app.commands.test", "register", "run scenario files: a mission's expected behaviour, checked after every tick"),
    "log": ("rowpilot.app.commands.log", "register", "print a transition log (.btlog or SQLite): a time window, a node's or a key's history"),
    "import": ("rowpilot.app.commands.import_tree", "register", "read BehaviorTree.CPP v4 XML (as Groot2 saves it) into a tree file"),
    "field": ("rowpilot.app.commands.field", "register", "draw field files from a generator spec of ranges"),
}


def register(sub: argparse._SubParsersAction, chosen: str | None) -> None:
    """Add every command's parser: the chosen one in full (its module imported), the others by name and help."""
    for name, (module, function, help_) in COMMANDS.items():
        if name == chosen:
            getattr(importlib.import_module(module), function)(sub)
        else:
            sub.add_parser(name, help=help_)
