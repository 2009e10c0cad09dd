"""Subcommands. Each module's ``register(subparsers)`` adds its parser and sets ``func``.

These are the only modules that bind sources and sinks to a tree, so the
only ones that import behaviours, trees, hardware and sim together.
"""

from __future__ import annotations

import argparse
from typing import Callable


class UsageError(Exception):
    """A bad argument or an unusable file or port: one line, exit status 2."""


def _commands() -> list[Callable[[argparse._SubParsersAction], None]]:
    from rowpilot.commands import export, replay, run, sim, tree_tools

    return [
        sim.register,
        run.register,
        replay.register,
        tree_tools.register_validate,
        tree_tools.register_show,
        tree_tools.register_schema,
        tree_tools.register_keys,
        export.register,
    ]


COMMANDS = _commands()
