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
At 80 x 24 every line fits (wrapped, never cut), the running branch stays in the tree panel
(a selector's unchosen children folded), and the panel takes 36 columns.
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


def help_line(extra: str = "", width: int = 200) -> str:
    """The keys, in one line of at most ``width`` columns (``extra``: the command's own, ", p pauses")."""
    line = f"keys: flag letter or 1-6 toggles it, space holds the motors, r resolves a call for help{extra}, q quits"
    if len(line) <= width:
        return line
    short = extra.replace(" pauses", " pause").replace(" speed", " speed")
    return f"keys: {' '.join(_LETTER.values())} or 1-6 flags, space hold, r resolve{short}, q quit"[:width]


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


def _wrap(items: list[str], width: int, sep: str = "  ") -> list[str]:
    """``items`` joined by ``sep`` into lines of at most ``width`` columns (an item is never split)."""
    lines: list[str] = []
    for item in items:
        if lines and len(lines[-1]) + len(sep) + len(item) <= width:
            lines[-1] += sep + item
        else:
            lines.append(item)
    return lines


def header(get: Callable[..., Any], flags: frozenset[str], held: bool, width: int,
           states_of: Sequence[str] = ()) -> list[str]:
    """The key values, in lines of at most ``width`` columns: wrapped, never cut, at 80 columns and up.

    ``states_of``: the state keys to show (``state_keys(loaded)``).
    """
    states = [f"{k.strip('/').rsplit('/', 1)[0]} {get(k)}" for k in states_of]
    g, mc = get(keys.GOALS), get(keys.MOTORS)
    faults = [k.rsplit("/", 1)[-1] for k in keys.KEYS if k.startswith("/faults/") and get(k)]
    drive = ["HELD (space releases)"] if held else []  # first: the operator's hold is never wrapped out of sight
    drive += [f"goals turning {g.turning:+.2f} forward {g.forward:.2f}" if g else "goals -"]
    drive += [f"motors L {mc.left} R {mc.right}"] if mc else []
    drive += [f"rows {get(keys.ROWS_PICKED)}"]
    fault_text = "faults " + (", ".join(faults) + "  -> motors stopped" if faults else "none")
    if width >= 110:
        flag_text = "flags " + " ".join(f"{_LETTER[n]}{'*' if n in flags else ' '}{n}" for n in FLAG_NAMES)
        lines = [*_wrap([f"module {get(keys.MODULE)!s:8}", *states], width), *_wrap(drive, width, "   "),
                 fault_text, flag_text]
    else:
        flag_text = f"flags on: {', '.join(n for n in FLAG_NAMES if n in flags) or 'none'}"
        lines = [*_wrap([f"module {get(keys.MODULE)!s}", *states], width), *_wrap(drive, width, "   "),
                 *_wrap([fault_text, flag_text], width, "   ")]
    call = get(keys.HELP)
    if call is not None:
        lines.insert(0, help_call_line(call))  # first: a call for help is never wrapped out of sight
    return [line[:width] for line in lines]  # a single item wider than the terminal is all that is ever cut


def help_call_line(call: Any) -> str:
    """The call for help standing, as the live views' first header line."""
    where = "position unknown" if call.x != call.x else f"at ({call.x:.2f}, {call.y:.2f})"
    aisle = "" if call.aisle is None else f" aisle {call.aisle}"
    since = "" if call.since != call.since else f" since {call.since:.0f} s"
    return f"!! HELP: {call.reason} {where}{aisle}{since}  -> motors stopped; r: resolved"


def tree_panel(root: py_trees.behaviour.Behaviour, snapshot: py_trees.visitors.SnapshotVisitor | None,
               width: int, rows: int) -> list[str]:
    """The tree with this tick's statuses, each line cut or padded to ``width``.

    When the whole tree does not fit, the nodes this tick visited; when those do not fit either,
    the running branch: the visited nodes, with every selector's children that it did not choose
    this tick folded (``[✕] ...``, one line for a run of them that ended alike), so the module that ran and its state
    machine's branch stay in view at 80 x 24.
    """
    visited = snapshot.visited if snapshot else {}
    previously = snapshot.previously_visited if snapshot else {}
    lines: list[str] = []
    for only_visited in (False, True):
        text = py_trees.display.unicode_tree(root, show_status=True, show_only_visited=only_visited,
                                             visited=visited, previously_visited=previously)
        lines = _ANSI.sub("", text).splitlines()  # py_trees colours statuses; the [✓] [✕] [*] marks stay
        if len(lines) <= rows:
            break
    else:
        lines = running_branch(root, visited, indent=2 if width < 48 else 4)
    more = len(lines) > rows
    lines = lines[:rows]
    if more and rows > 1:
        lines[-1] = "..."
    return [line[:width].ljust(width) for line in lines] + [" " * width] * (rows - len(lines))


def running_branch(root: py_trees.behaviour.Behaviour, visited: dict[Any, Any], indent: int = 4) -> list[str]:
    """The visited nodes in py_trees' text form, a selector's unchosen children folded to one line each
    (``indent`` columns a level: 2 in a narrow panel, where py_trees' 4 would push the branch off its edge)."""
    symbols = py_trees.display.unicode_symbols

    def kind(node: py_trees.behaviour.Behaviour) -> str:
        if isinstance(node, py_trees.composites.Parallel):
            return "parallel"
        if isinstance(node, py_trees.decorators.Decorator):
            return "decorator"
        if isinstance(node, py_trees.composites.Sequence):
            return "sequence_with_memory" if node.memory else "sequence_without_memory"
        if isinstance(node, py_trees.composites.Selector):
            return "selector_with_memory" if node.memory else "selector_without_memory"
        return "behaviour"

    out: list[str] = []
    pad = " " * indent

    def walk(node: py_trees.behaviour.Behaviour, depth: int, folded: bool) -> None:
        message = f" -- {node.feedback_message}" if node.feedback_message and not folded else ""
        more = " ..." if folded and node.children else ""
        out.append(f"{pad * depth}{symbols[kind(node)]} {node.name} [{symbols[node.status]}]{message}{more}")
        if folded:
            return
        chosen = node.current_child if isinstance(node, py_trees.composites.Selector) else None
        shown = [c for c in node.children if c.id in visited]
        i = 0
        while i < len(shown):
            child = shown[i]
            # A run of leaves that ended alike is one line: the branch below them matters more.
            run = 1
            while (i + run < len(shown) and not child.children and not shown[i + run].children
                   and shown[i + run].status == child.status and chosen is None):
                run += 1
            # So is a run of a selector's children it did not choose that ended alike (modules that
            # did not run): folded, each would take a line the chosen branch needs at 80 x 24.
            while (chosen is not None and child is not chosen and i + run < len(shown)
                   and shown[i + run] is not chosen and shown[i + run].status == child.status):
                run += 1
            if run > 1 and chosen is not None:
                names = ", ".join(c.name for c in shown[i:i + run])
                out.append(f"{pad * (depth + 1)}{symbols[kind(child)]} {names} [{symbols[child.status]}] ...")
            elif run > 1:
                names = ", ".join(c.name for c in shown[i:i + run])
                out.append(f"{pad * (depth + 1)}{symbols['behaviour']} {names} [{symbols[child.status]}]")
            else:
                walk(child, depth + 1, folded=chosen is not None and child is not chosen)
            i += run

    walk(root, 0, folded=False)
    return out


def tree_width(cols: int) -> int:
    """The tree panel's fixed width for a terminal of ``cols`` columns."""
    return max(24, min(60, cols * 9 // 20))
