"""What ``sim --live`` and ``run --live`` share: one set of keys, one header, one tree panel.

Keys (single presses): a flag's letter (``b`` basketFull, ``l`` batteryLow,
``a`` armBusy, ``h`` goHomeRequest, ``d`` batteryDead, ``o``
obstacleWhileTurning) or its number ``1``-``6`` toggles it; space holds or
releases the motors (an operator stop: the treads get the controller's stop
whatever the tree decides); ``q`` ends the run. The simulator adds ``p``
(pause) and ``+``/``-`` (speed).

The layout: a header of the key values (module and the state of whichever
state machines the mission has, goals, motors, faults, flags), then the tree
in a panel of fixed width (so whatever is drawn beside it does not jump),
narrowed to the nodes this tick visited when the whole tree does not fit.
At 80 x 24 the header takes 6 lines and the panel 36 columns.
"""

from __future__ import annotations

import re
from typing import Any, Callable, Sequence

import py_trees

from rowpilot.core import keys
from rowpilot.core.values import FLAG_KEYS, FLAG_NAMES
from rowpilot.trees.loader import LoadedTree


HOLD_KEY = " "
QUIT_KEYS = "qQ"
RESOLVE_KEY = "r"  # the operator answers the call for help standing

_ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")
_LETTER = {v: k for k, v in FLAG_KEYS.items() if k.isalpha()}


def help_line(extra: str = "") -> str:
    return f"keys: flag letter or 1-6 toggles it, space holds the motors, r resolves a call for help{extra}, q quits"


def handle_keys(pressed: str, toggle: Callable[[str], None], hold: Callable[[], None],
                other: Callable[[str], None] | None = None, resolve: Callable[[], None] | None = None) -> bool:
    """Act on keys: flags, the operator hold, "resolved", and ``other`` for the rest; True when a quit key came."""
    for ch in pressed:
        if ch in QUIT_KEYS:
            return True
        flag = FLAG_KEYS.get(ch.lower())
        if flag is not None:
            toggle(flag)
        elif ch == HOLD_KEY:
            hold()
        elif ch in (RESOLVE_KEY, RESOLVE_KEY.upper()) and resolve is not None:
            resolve()
        elif other is not None:
            other(ch)
    return False


def state_keys(loaded: LoadedTree) -> tuple[str, ...]:
    """The state machines' keys of the mission that runs (trees/mission_keys.py: the web page's too)."""
    return loaded.mission_keys().states


def header(get: Callable[..., Any], flags: frozenset[str], held: bool, width: int,
           states_of: Sequence[str] = ()) -> list[str]:
    """The key values, in lines of at most ``width`` columns; ``states_of``: the state keys to show."""
    states = "  ".join(f"{k.strip('/').rsplit('/', 1)[0]} {get(k)}" for k in states_of)
    g, mc = get(keys.GOALS), get(keys.MOTORS)
    faults = [k.rsplit("/", 1)[-1] for k in keys.KEYS if k.startswith("/faults/") and get(k)]
    lines = [
        f"module {get(keys.MODULE)!s:8} {states}",
        (f"goals turning {g.turning:+.2f} forward {g.forward:.2f}" if g else "goals -")
        + (f"   motors L {mc.left} R {mc.right}" if mc else "")
        + f"   rows {get(keys.ROWS_PICKED)}"
        + ("   HELD (space releases)" if held else ""),
        "faults " + (", ".join(faults) + "  -> motors stopped" if faults else "none"),
        ("flags " + " ".join(f"{_LETTER[n]}{'*' if n in flags else ' '}{n}" for n in FLAG_NAMES)) if width >= 110
        else f"flags on: {', '.join(n for n in FLAG_NAMES if n in flags) or 'none'}   keys {' '.join(_LETTER.values())}, "
             "space hold, q quit",
    ]
    call = get(keys.HELP)
    if call is not None:
        lines.insert(0, help_call_line(call))
    return [line[:width] for line in lines]


def help_call_line(call: Any) -> str:
    """The call for help standing, as the live views' first header line."""
    where = "position unknown" if call.x != call.x else f"at ({call.x:.2f}, {call.y:.2f})"
    aisle = "" if call.aisle is None else f" aisle {call.aisle}"
    since = "" if call.since != call.since else f" since {call.since:.0f} s"
    return f"!! HELP: {call.reason} {where}{aisle}{since}  -> motors stopped; r: resolved"


def tree_panel(root: py_trees.behaviour.Behaviour, snapshot: py_trees.visitors.SnapshotVisitor | None,
               width: int, rows: int) -> list[str]:
    """The tree with this tick's statuses, each line cut or padded to ``width``; visited nodes only if too long."""
    visited = snapshot.visited if snapshot else {}
    previously = snapshot.previously_visited if snapshot else {}
    lines: list[str] = []
    for only_visited in (False, True):
        text = py_trees.display.unicode_tree(root, show_status=True, show_only_visited=only_visited,
                                             visited=visited, previously_visited=previously)
        lines = _ANSI.sub("", text).splitlines()  # py_trees colours statuses; the [✓] [✕] [*] marks stay
        if len(lines) <= rows:
            break
    lines = lines[:rows]
    if len(lines) == rows and rows > 1:
        lines[-1] = "..."
    return [line[:width].ljust(width) for line in lines] + [" " * width] * (rows - len(lines))


def tree_width(cols: int) -> int:
    """The tree panel's fixed width for a terminal of ``cols`` columns."""
    return max(24, min(60, cols * 9 // 20))
