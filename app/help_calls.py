"""Calls for help: their lifetime, each new call once, and ``--on-help COMMAND`` run for it off the tick's thread.

:class:`HelpKeeper` (the runner's, around every tick) ends a call whose
branch stopped running: a call stands while a ``CallForHelp`` leaf ticks,
and when none ticked in a tick (the cause went by itself: the branch before
it succeeds again) the call is cleared after that tick.

:class:`HelpWatch` is an after-tick handler of a :class:`~rowpilot.app.runner.Runner`:
it compares ``/mission/help`` with the last tick's and keeps this tick's
change (``event``: a call raised, or cleared) for whoever records the tick
(the capture's ``help``), and counts the calls. :class:`OnHelpCommand`
runs a shell command once per call, with the call in its environment::

    ROWPILOT_HELP_REASON   why the robot stands still
    ROWPILOT_HELP_X        where, m along the rows from the start ("nan": it does not know)
    ROWPILOT_HELP_Y        m left of the start aisle's centre line
    ROWPILOT_HELP_AISLE    the aisle (empty: it does not know)
    ROWPILOT_HELP_TIME     the clock time of the call (simulated seconds in sim)

The command is started by a thread of its own (starting a process can take
milliseconds, longer than a tick can spare) and never holds the robot: a
command that fails or hangs is reported on standard error and the run goes
on.
"""

from __future__ import annotations

import math
import operator
import os
import queue
import subprocess
import sys
import threading
from typing import IO, Any

import py_trees

from rowpilot.behaviours.help import CallForHelp
from rowpilot.core import keys

__all__ = ["HelpKeeper", "HelpWatch", "OnHelpCommand", "help_environment", "add_on_help_argument", "RAISED", "CLEARED"]

RAISED, CLEARED = "raised", "cleared"
#: Seconds close() waits for the commands still running before it leaves them.
CLOSE_WAIT_S = 10.0


def add_on_help_argument(p: Any) -> None:
    """``--on-help COMMAND`` (rowpilot run and rowpilot sim)."""
    p.add_argument("--on-help", metavar="COMMAND",
                   help="run the shell command COMMAND once per call for help (the reason and place in "
                        "ROWPILOT_HELP_REASON, _X, _Y, _AISLE, _TIME), from a thread of its own")


def help_environment(call: Any) -> dict[str, str]:
    """The ROWPILOT_HELP_* variables of a call (a :class:`~rowpilot.core.values.Help`)."""
    def num(v: float) -> str:
        return "nan" if v is None or not math.isfinite(v) else f"{v:.3f}"

    return {
        "ROWPILOT_HELP_REASON": str(call.reason),
        "ROWPILOT_HELP_X": num(call.x),
        "ROWPILOT_HELP_Y": num(call.y),
        "ROWPILOT_HELP_AISLE": "" if call.aisle is None else str(call.aisle),
        "ROWPILOT_HELP_TIME": num(call.since),
    }


_UPDATES = operator.attrgetter("updates")


class HelpKeeper:
    """Clears ``/mission/help`` after a tick in which no ``CallForHelp`` ticked (see the module docstring)."""

    def __init__(self, root: py_trees.behaviour.Behaviour, clear: Any) -> None:
        self.leaves = [n for n in root.iterate() if isinstance(n, CallForHelp)]
        self.clear = clear  # writes None to /mission/help
        self._counts: list[int] = []

    def before_tick(self) -> None:
        if self.leaves:
            # (map with attrgetter: no comprehension frame, every tick of a tree with a CallForHelp)
            self._counts = list(map(_UPDATES, self.leaves))

    def after_tick(self) -> None:
        if py_trees.blackboard.Blackboard.storage.get(keys.HELP) is None:
            return
        if not any(leaf.updates != n for leaf, n in zip(self.leaves, self._counts)):
            self.clear()


class HelpWatch:
    """After each tick: did a call for help start or end? (``event``), and every call so far (``calls``)."""

    def __init__(self) -> None:
        self.current: Any = None
        self.event: tuple[str, Any] | None = None  # this tick's change: (RAISED, call) or (CLEARED, None)
        self.calls: list[Any] = []
        self.listeners: list[Any] = []  # called with each new call, in the tick thread

    def __call__(self, runner: Any) -> None:
        call = runner.get(keys.HELP)
        if call == self.current:
            self.event = None
            return
        if call is None:
            self.event = (CLEARED, None)
        else:
            # A call whose time or reason changed without clearing in between is a new call too.
            self.event = (RAISED, call)
            self.calls.append(call)
            for listener in self.listeners:
                listener(call)
        self.current = call

    def capture_value(self) -> dict[str, Any] | None:
        """This tick's change as the capture line's ``help`` (None: nothing changed)."""
        if self.event is None:
            return None
        what, call = self.event
        if what == CLEARED:
            return {"cleared": True}
        def num(v: float) -> float | None:
            return None if v is None or not math.isfinite(v) else round(float(v), 3)

        return {"reason": str(call.reason), "x": num(call.x), "y": num(call.y), "aisle": call.aisle}


class OnHelpCommand:
    """Run ``command`` (a shell command line) once per call for help, from a thread of its own."""

    def __init__(self, command: str, err: IO[str] = sys.stderr) -> None:
        self.command = command
        self.err = err
        self.started = 0
        self.failed = 0
        self._queue: queue.Queue[Any] = queue.Queue()
        self._thread = threading.Thread(target=self._serve, name="on-help", daemon=True)
        self._thread.start()

    def __call__(self, call: Any) -> None:
        """Queue one run for this call (the tick thread: returns at once)."""
        self._queue.put(call)

    def _serve(self) -> None:
        while True:
            call = self._queue.get()
            if call is None:
                return
            env = {**os.environ, **help_environment(call)}
            self.started += 1
            try:
                done = subprocess.run(self.command, shell=True, env=env, stdin=subprocess.DEVNULL, timeout=300)
            except (OSError, subprocess.TimeoutExpired) as exc:
                self.failed += 1
                print(f"rowpilot: --on-help: {self.command!r} failed: {exc}", file=self.err)
                continue
            if done.returncode != 0:
                self.failed += 1
                print(f"rowpilot: --on-help: {self.command!r} exited with status {done.returncode}", file=self.err)

    def close(self, wait: float = CLOSE_WAIT_S) -> None:
        """Let the queued commands run (up to ``wait`` s), then stop the thread."""
        self._queue.put(None)
        self._thread.join(wait)
        if self._thread.is_alive():
            print(f"rowpilot: --on-help: {self.command!r} still running after {wait:g} s; left to finish alone",
                  file=self.err)
