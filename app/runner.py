"""Run a loaded tree: bind sources and sinks, tick, and report what it decided.

The commands (replay, sim, run) build a :class:`Runner` with their bindings;
nothing here knows where the bytes come from.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import py_trees

from rowpilot.core import keys
from rowpilot.app.errors import UsageError
from rowpilot.app.help_calls import HelpKeeper
from rowpilot.engine import DEFAULT_ENGINE, ENGINES, Engine
from rowpilot.app.tree_guard import TreeGuard
from rowpilot.trees import LoadedTree, load_tree



class TreeSetupError(UsageError, RuntimeError):
    """A leaf's setup() refused the bindings (no clock for a timer, no port): one line, exit status 2."""


class Runner:
    """One tree, bound and set up. The py_trees blackboard is global, so one Runner at a time.

    ``bindings`` are passed to ``BehaviourTree.setup(**bindings)``: the
    sources and sinks the leaves' ``source``/``sink`` parameters name, and
    optionally ``clock``. ``engine`` chooses the tick path: ``"rowpilot"``
    (rowpilot.engine: py_trees' semantics, compiled once) or ``"py_trees"``
    (py_trees' own generators).
    """

    def __init__(self, tree: str | Path | LoadedTree, bindings: dict[str, Any], render: bool = False,
                 engine: str = DEFAULT_ENGINE) -> None:
        if engine not in ENGINES:
            raise ValueError(f"unknown engine {engine!r} (one of: {', '.join(ENGINES)})")
        py_trees.blackboard.Blackboard.clear()
        self.loaded = tree if isinstance(tree, LoadedTree) else load_tree(tree)
        self.tree = self.loaded.behaviour_tree()
        self._writer = py_trees.blackboard.Client(name="Runner")
        for key in (*self.loaded.initial, *(k for k in keys.KEYS if k.startswith("/faults/")), keys.HELP, keys.HELP_RESOLVED):
            self._writer.register_key(key=key, access=py_trees.common.Access.WRITE)
        for key in keys.KEYS:
            if key.startswith("/faults/"):
                self._writer.set(key, False)
        # No call for help yet, whatever the tree: every display shows the key, and "resolved" has one to write.
        self._writer.set(keys.HELP, None)
        self._writer.set(keys.HELP_RESOLVED, False)
        #: The operator pressed "resolved" before the tick just run (the capture's "resolved": an input).
        self.resolved_this_tick = False
        self._pressed = False
        for key, value in self.loaded.initial.items():
            self._writer.set(key, value)
        self.snapshot: py_trees.visitors.SnapshotVisitor | None = None
        if render:
            self.snapshot = py_trees.visitors.SnapshotVisitor()
            self.tree.visitors.append(self.snapshot)
        self.bindings = dict(bindings)
        try:
            self.tree.setup(**bindings)
        except RuntimeError as exc:  # a leaf needs a binding this command has not got (a clock, a port): one line
            raise TreeSetupError(f"the tree cannot start here: {exc}") from None
        #: The tick path asked for; ``engine`` is None for py_trees ticking (asked for, or after a hot reload).
        self.engine_name = engine
        self.engine = Engine(self.tree.root) if engine == "rowpilot" else None
        #: Called with the runner after a new tree replaced the old one (hot reload).
        self.on_swap: list[Callable[["Runner"], None]] = []
        # Called with the runner after every tick (monitors take their snapshot here).
        self.after_tick: list[Callable[["Runner"], None]] = []
        #: Which tree this is (rowpilot.app.provenance), when the command knows: captures name it.
        self.provenance: Any = None
        #: The monitors' views of this tree (pickled), when whoever built it made them (the reload process does).
        self.tree_views: Any = None
        #: After each tick: a failed root, or no MotorsOut ticked -> the stop and /faults/tree_failed.
        self.guard = TreeGuard(self.tree.root, bindings, self.set_fault)
        #: A call for help lasts while a CallForHelp leaf ticks; the keeper clears it after a tick none did.
        self.help_keeper = HelpKeeper(self.tree.root, self._clear_help)
        self.count = 0
        self._before: dict[str, Any] = {}

    @property
    def root(self) -> py_trees.behaviour.Behaviour:
        return self.tree.root

    def tick(self) -> None:
        self.resolved_this_tick, self._pressed = self._pressed, False
        if self.snapshot is not None:
            self._before = {k: _display_value(v) for k, v in py_trees.blackboard.Blackboard.storage.items()}
        self.guard.before_tick()
        self.help_keeper.before_tick()
        if self.engine is not None:
            if self.tree.visitors or self.tree.pre_tick_handlers or self.tree.post_tick_handlers:
                self.engine.tick_tree(self.tree)
            else:
                self.engine.tick()
                self.tree.count += 1
        elif self.tree.visitors or self.tree.pre_tick_handlers or self.tree.post_tick_handlers:
            self.tree.tick()
        else:
            # BehaviourTree.tick() walks the whole tree once more after the
            # tick for "full" visitors even when there are none: a third of
            # the mission's tick. With no visitors or handlers, ticking the
            # root is the same tick without that walk.
            self.tree.root.tick_once()
            self.tree.count += 1
        self.guard.after_tick()
        self.help_keeper.after_tick()
        self.count += 1
        for handler in self.after_tick:
            handler(self)

    def replace_tree(self, loaded: LoadedTree, compile_engine: bool = True) -> None:
        """Tick ``loaded`` from now on, keeping the blackboard (see rowpilot.app.reload; its leaves are set up).

        ``compile_engine`` False: tick it with stock py_trees (the same
        semantics, without the engine's tens of ms of compiling).
        """
        visitors = self.tree.visitors
        self.loaded = loaded
        self.tree = loaded.behaviour_tree()
        self.tree.visitors.extend(visitors)
        if self.engine_name == "rowpilot":
            self.engine = Engine(self.tree.root) if compile_engine else None
        for key, value in loaded.initial.items():
            if key not in py_trees.blackboard.Blackboard.storage:  # a key the old tree never had: its initial value
                self._writer.register_key(key=key, access=py_trees.common.Access.WRITE)
                self._writer.set(key, value)
        self.guard = TreeGuard(self.tree.root, self.bindings, self.set_fault)  # the new tree's MotorsOut
        self.help_keeper = HelpKeeper(self.tree.root, self._clear_help)
        for handler in self.on_swap:
            handler(self)

    def visited(self) -> set[Any] | None:
        """The py_trees ids (``node.id``) of the nodes the last tick visited, once :meth:`watch_visits` was called."""
        return set(self.snapshot.visited) if self.snapshot is not None else None

    def watch_visits(self) -> None:
        """Track which nodes each tick visits (py_trees' SnapshotVisitor; ticks take the visitor path)."""
        if self.snapshot is None:
            self.snapshot = py_trees.visitors.SnapshotVisitor()
            self.tree.visitors.append(self.snapshot)

    def get(self, key: str, default: Any = None) -> Any:
        return py_trees.blackboard.Blackboard.storage.get(key, default)

    def set_fault(self, key: str, value: bool) -> None:
        """Raise or clear a run-time fault key (``/faults/...``) that the tree reads."""
        self._writer.set(key, value)

    def _clear_help(self) -> None:
        self._writer.set(keys.HELP, None)

    def resolve_help(self) -> None:
        """The operator pressed "resolved": the tree reads it at its next tick (between ticks, tick thread)."""
        self._writer.set(keys.HELP_RESOLVED, True)
        self._pressed = True

    def faults(self) -> frozenset[str]:
        return frozenset(k for k in keys.KEYS if k.startswith("/faults/") and py_trees.blackboard.Blackboard.storage.get(k))

    def trace(self) -> dict[str, Any]:
        """The trace line of the tick just run (replay-format.md), plus ``motors_raw``."""
        s = py_trees.blackboard.Blackboard.storage
        goals = s.get(keys.GOALS)
        motors = s.get(keys.MOTORS)
        raw = s.get(keys.MOTORS_RAW)
        return {
            "tick": self.count - 1,
            "module": s.get(keys.MODULE),
            "direction": s.get(keys.DIRECTION),
            "next_turn": s.get(keys.NEXT_TURN),
            "rows_picked": s.get(keys.ROWS_PICKED),
            "readings": list(s.get(keys.READINGS, ())),
            "goals": None if goals is None else {"turning": goals.turning, "forward": goals.forward},
            "motors": None if motors is None else {"left": motors.left, "right": motors.right},
            "state": {"picking": s.get(keys.PICKING_STATE), "go_home": s.get(keys.GO_HOME_STATE)},
            "motors_raw": None if raw is None else {"left": raw[0], "right": raw[1]},
        }

    def render(self, clock: float | None = None, collapse: bool = True) -> str:
        """This tick as text: its number and clock, the tree with each node's status, the keys that changed.

        ``collapse`` draws only the nodes this tick visited (py_trees'
        ``show_only_visited``, as the live view does when the tree does not
        fit); the changed keys are ``key = value`` lines.
        """
        visited = self.snapshot.visited if self.snapshot else None
        previously = self.snapshot.previously_visited if self.snapshot else None
        tree = py_trees.display.unicode_tree(self.root, show_status=True, visited=visited, previously_visited=previously,
                                             show_only_visited=collapse and visited is not None)
        board = "\n".join(f"  {k} = {show_value(v)}" for k, v in self.changed().items()) or "  (no blackboard key changed)"
        when = f"  t {clock:.3f} s" if clock is not None else ""
        return f"── tick {self.count - 1}{when} ──\n{tree}\n{board}\n"

    def changed(self) -> dict[str, Any]:
        """The keys this tick changed (with a render snapshot; the 360-entry arrays are left out)."""
        return {k: v for k, v in sorted(py_trees.blackboard.Blackboard.storage.items())
                if not hasattr(v, "tobytes") and self._before.get(k, _MISSING) != _display_value(v)}

    def shutdown(self) -> None:
        self.tree.shutdown()


_MISSING = object()


def show_value(v: Any) -> str:
    """A blackboard value as a person reads it: sets sorted without Python's set syntax, floats to 4 places."""
    if isinstance(v, (set, frozenset)):
        return "{" + ", ".join(sorted(map(str, v))) + "}"
    if isinstance(v, float):
        return f"{v:.4g}"
    if hasattr(v, "_asdict"):
        return f"{type(v).__name__}(" + ", ".join(f"{k}={show_value(x)}" for k, x in v._asdict().items()) + ")"
    if isinstance(v, tuple):
        return "(" + ", ".join(show_value(x) for x in v) + ")"
    return str(v)


def _display_value(v: Any) -> Any:
    # numpy arrays do not compare to a single bool; compare their bytes.
    return v.tobytes() if hasattr(v, "tobytes") else v
