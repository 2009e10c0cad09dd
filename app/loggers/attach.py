"""``--btlog FILE.btlog`` and ``--log FILE.sqlite`` on ``run``, ``sim`` and ``replay``: the loggers on a runner.

After every tick the runner's ``after_tick`` hands the tick to
:class:`TransitionLog`, which reads what changed (transitions.py) and queues
it for the writers' threads; the tick never waits for a disk. Time is the
run's clock from its first tick (simulated seconds in ``sim``, the capture's
clock in ``replay``, monotonic seconds in ``run``).

A hot reload (``--watch``) swaps in a tree the logs were not opened for:
its transitions are not logged from then on (a line on standard error says
so); the SQLite log keeps logging the blackboard.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any, Callable

from rowpilot.app.errors import UsageError
from rowpilot.app.loggers.btlog import BtlogWriter
from rowpilot.app.loggers.sqlite import SqliteWriter
from rowpilot.app.loggers.transitions import BoardWatch, StatusWatch


def add_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("transition logs")
    g.add_argument("--btlog", type=Path, metavar="FILE.btlog",
                   help="log every status transition in BehaviorTree.CPP's FileLogger2 format, which Groot2 opens")
    g.add_argument("--log", type=Path, metavar="FILE.sqlite",
                   help="log the transitions and the blackboard's changes to SQLite (read it with 'rowpilot log')")
    g.add_argument("--log-append", action="store_true", help="with --log: add this run to the file as a new session")


def check(args: argparse.Namespace) -> None:
    """UsageError now for a log that could not be written (``rowpilot run`` checks before opening a port)."""
    for path, what in ((getattr(args, "btlog", None), "--btlog"), (getattr(args, "log", None), "--log")):
        if path is None:
            continue
        if what == "--btlog" and path.suffix != ".btlog":
            raise UsageError(f"--btlog {path}: the name must end in .btlog (Groot2 opens no other)")
        # Checked without creating it: a run refused later must not leave an empty log behind.
        folder = path.parent if str(path.parent) else Path(".")
        if not folder.is_dir():
            raise UsageError(f"{what} {path}: cannot write: no such folder {folder}")
        if not os.access(path if path.exists() else folder, os.W_OK) or path.is_dir():
            raise UsageError(f"{what} {path}: cannot write: permission denied" if not path.is_dir()
                             else f"{what} {path}: cannot write: it is a folder")


def wanted(args: argparse.Namespace) -> bool:
    return getattr(args, "btlog", None) is not None or getattr(args, "log", None) is not None


class TransitionLog:
    """The loggers of one run, fed by the runner after every tick."""

    def __init__(self, runner: Any, clock: Callable[[], float] | None, btlog: Path | None = None,
                 sqlite: Path | None = None, append: bool = False, warn: Any = None) -> None:
        from rowpilot.app.testing.standins import node_path
        from rowpilot.trees.btcpp import export

        self.runner = runner
        self.clock = clock
        self.warn = warn or sys.stderr
        ex = export(runner.loaded, metadata=True)
        self.status = StatusWatch(ex)
        self.board = BoardWatch() if sqlite is not None else None
        self.root = runner.root
        self.zero: float | None = None
        self.btlog: BtlogWriter | None = None
        self.sqlite: SqliteWriter | None = None
        try:
            if btlog is not None:
                self.btlog = BtlogWriter(btlog, ex.xml)
            if sqlite is not None:
                nodes = [(node_path(node), uid) for uid, node in sorted(ex.nodes.items())]
                self.sqlite = SqliteWriter(sqlite, ex.xml, nodes, append=append)
        except (OSError, ValueError, Exception) as exc:  # noqa: BLE001 - a file we cannot write is one line
            self.close()
            what = getattr(exc, "strerror", None) or str(exc)
            raise UsageError(f"cannot write the transition log: {what}") from None
        runner.after_tick.append(self.after_tick)
        runner.on_swap.append(self.swapped)

    def after_tick(self, runner: Any) -> None:
        t = self.clock() if self.clock is not None else (runner.count - 1) * 0.01
        if self.zero is None:
            self.zero = t
        t_us = int(round((t - self.zero) * 1e6))
        changes = self.status.changes() if runner.root is self.root else []
        if self.btlog is not None and changes:
            self.btlog.add(t_us, changes)
        if self.sqlite is not None:
            self.sqlite.add(t_us, runner.count - 1, changes, self.board.changes() if self.board else [])

    def swapped(self, runner: Any) -> None:
        print(f"rowpilot: the tree was reloaded at tick {runner.count}: the transition log holds the first tree, "
              "and its transitions stop here", file=self.warn)

    def close(self) -> None:
        for w in (self.btlog, self.sqlite):
            if w is not None:
                w.close()


def attach(args: argparse.Namespace, runner: Any, clock: Callable[[], float] | None) -> TransitionLog | None:
    """The loggers ``--btlog`` / ``--log`` ask for, on ``runner``; None if neither was given."""
    if not wanted(args):
        return None
    check(args)
    return TransitionLog(runner, clock, args.btlog, args.log, getattr(args, "log_append", False))


__all__ = ["TransitionLog", "add_arguments", "attach", "wanted"]
