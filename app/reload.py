"""Hot reload: a tree file saved while the robot runs is re-validated and, if valid, swapped in between two ticks.

Nothing of it can make a tick late:

- the *reload process* (:func:`reload_main`, a helper process:
  :mod:`rowpilot.app.helpers`) watches the modification times of every file the running tree
  was built from (the mission and its subtrees), and when one changes, reads
  (bounded: :data:`rowpilot.trees.loader.MAX_TREE_BYTES`), parses and builds
  the tree, to validate it whole. An invalid one is a ``file:line:col``
  message; a valid one is sent as what it parsed (the YAML documents,
  :func:`rowpilot.core.yamlfile.recorded`) with the monitors' views of it;
- in the control process a *preparation thread* builds the new tree from
  those documents (no file read, no YAML parsed) and works out which leaves
  carry over. It shares the interpreter, so in ``run`` it runs only in the
  ticks' idle time, stopping before each tick (:class:`IdleSlices`);
- the tick thread, in :meth:`TreeWatcher.poll` between two ticks, *commits*
  the prepared swap: stops the old tree's leaves that do not carry over, sets
  up the new ones, and ticks the new tree from the next tick on
  (docs/safety.md has what the commit costs).

A reloaded tree is ticked by py_trees' own ticking, not by the compiled
engine (rowpilot.engine: the same semantics, ten times faster): compiling
it takes tens of milliseconds, in calls to ``compile()`` that hold the
interpreter for up to 30 ms each, which no thread can interrupt and no tick
can wait for. The field mission's tick takes about 0.5 ms that way; restart
the run to have the engine again.

What a swap keeps, so the motor wire sees no gap and no stale command:

- the blackboard, as it is (``initial:`` values are written only for keys the
  old tree never wrote);
- every leaf that is the same in both trees (same type, same parameters and
  ports, at the same path of node names) is *moved* into the new tree rather
  than rebuilt: ``LidarIn`` keeps its decoder, its table and its freshness,
  ``MotorsOut`` the last command it wrote. Only the new leaves are set up.

Leaves of the old tree that are not reused and were RUNNING are stopped
(their ``terminate`` runs), and their blackboard clients are unregistered.

BehaviorTree.CPP's maintainers declined hot reload (issues #202, #776); the
py_trees idiom it follows here is that a tree is only data between two ticks.
"""

from __future__ import annotations

import gc
import logging
import os
import pickle
import socket
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import py_trees

from rowpilot.core.yamlfile import FileError, Where, preloaded, recorded
from rowpilot.trees import LoadedTree, load_tree

if TYPE_CHECKING:
    from rowpilot.app.runner import Runner

log = logging.getLogger("rowpilot.app.reload")

#: Seconds between two looks at the files' modification times.
POLL_EVERY = 0.25
#: The switch interval while the preparation thread runs (s): how long the tick may wait for the interpreter.
PREPARE_SWITCH_INTERVAL = 0.001
#: The most a parsed tree may take, pickled, to be hot-reloaded: the preparation thread unpickles it in one call
#: that nothing interrupts (the field mission's is 28 KB, a fraction of a millisecond). About a 100 KB tree file.
MAX_PARSED_BYTES = 256 << 10
#: What the reload process may send at most (a parsed tree and its views), and the tick reads per poll.
MAX_MESSAGE_BYTES = 16 << 20
READ_PER_POLL = 256 << 10
#: The preparation thread stops this long before the next tick is due (its clock is checked every few calls).
IDLE_MARGIN_S = 0.003


class IdleSlices:
    """Lets a thread run Python only while the tick thread sleeps: from the end of a tick until shortly before the next.

    A thread that shares the interpreter takes it from the tick thread for a
    switch interval at a time, and on a loaded machine each hand-over also
    waits for the OS to schedule the other thread: a 5 ms sleep of the tick
    thread woke 7 ms late (median) while a tree was built beside it. So the
    preparation thread runs only in the tick's idle time. The tick thread
    calls :meth:`grant` after each tick with the time the next one is due;
    the worker's profile hook (:meth:`hook`, installed in the worker with
    ``sys.setprofile``) looks at the clock every 32 calls and, past that time
    less :data:`IDLE_MARGIN_S`, waits (releasing the interpreter) for the next
    grant. A call into C that outlasts the margin still runs to its end.
    """

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self.clock = clock
        self.until = 0.0
        self.waits = 0
        self._go = threading.Event()
        self._count = 0
        self._grants = 0

    def grant(self, next_tick: float) -> None:
        self.until = next_tick - IDLE_MARGIN_S
        self._grants += 1
        self._go.set()

    def release(self) -> None:
        """Let the worker run to its end (closing: nothing waits for a tick any more)."""
        self.until = float("inf")
        self._go.set()

    def fresh(self) -> None:
        """Wait for the next grant: a whole idle time ahead (for work that cannot stop half-way)."""
        grants = self._grants
        while grants == self._grants and self.until != float("inf"):
            self._go.clear()
            if grants == self._grants:
                self._go.wait(1.0)

    def hook(self, frame: Any, event: str, arg: Any) -> None:
        self._count += 1
        if self._count & 31 or self.clock() < self.until:
            return
        grants = self._grants
        self._go.clear()
        if grants == self._grants:  # no grant came in between
            self.waits += 1
            self._go.wait()


def _signature(node: py_trees.behaviour.Behaviour) -> tuple | None:
    """What makes two leaves the same leaf: type, parameters and ports as written (None: never reuse)."""
    origin = getattr(node, "rowpilot_leaf", None)
    if origin is None or node.children:
        return None
    return (origin.type, repr(sorted(origin.params.items())), tuple(sorted(origin.ports.items())),
            tuple(sorted(k for client in node.blackboards for k in client.remappings.values())))


def _paths(root: py_trees.behaviour.Behaviour) -> dict[tuple, py_trees.behaviour.Behaviour]:
    """Leaves by (path of names from the root, signature); repeated keys get a running index."""
    out: dict[tuple, py_trees.behaviour.Behaviour] = {}

    def walk(node: py_trees.behaviour.Behaviour, path: tuple[str, ...]) -> None:
        here = (*path, node.name)
        sig = _signature(node)
        if sig is not None:
            key = (here, sig, 0)
            while key in out:
                key = (here, sig, key[2] + 1)
            out[key] = node
        for child in node.children:
            walk(child, here)

    walk(root, ())
    return out


@dataclass
class SwapPlan:
    """A new tree, built, with the old leaves that carry over already in place (the old tree untouched)."""

    loaded: LoadedTree
    kept: list[tuple[py_trees.behaviour.Behaviour, py_trees.behaviour.Behaviour | None]] = field(default_factory=list)
    replaced: list[py_trees.behaviour.Behaviour] = field(default_factory=list)  # fresh leaves the kept ones stand for
    #  (already unregistered from the blackboard by plan_swap)
    dropped: list[py_trees.behaviour.Behaviour] = field(default_factory=list)  # old leaves not carried over
    views: Any = None
    provenance: Any = None


def plan_swap(old_root: py_trees.behaviour.Behaviour, loaded: LoadedTree) -> SwapPlan:
    """Put the old tree's matching leaves into ``loaded`` in place of its fresh ones.

    Only the new tree is changed (a kept leaf's ``parent`` is set at the
    commit), and the fresh leaves it drops are unregistered from py_trees'
    blackboard, so this may run while the old tree ticks on another thread.
    """
    old = _paths(old_root)
    new = _paths(loaded.root)
    plan = SwapPlan(loaded)
    kept: set[int] = set()
    for key, fresh in new.items():
        previous = old.get(key)
        if previous is None:
            continue
        parent = fresh.parent
        if parent is None:  # a one-leaf tree: the root itself is kept
            loaded.root = previous
        elif isinstance(parent, py_trees.decorators.Decorator):
            parent.decorated = previous
            parent.children[0] = previous
        else:
            parent.children[parent.children.index(fresh)] = previous
        plan.kept.append((previous, parent))
        plan.replaced.append(fresh)
        kept.add(id(previous))
        # The fresh leaf is ticked by no tree: its blackboard registrations go now, not between two ticks
        # (py_trees' unregistering hashes a uuid per key: a few ms for the field mission).
        _unregister(fresh)
    plan.dropped = [node for node in old.values() if id(node) not in kept]
    return plan


def commit_swap(runner: "Runner", plan: SwapPlan, compile_engine: bool = True) -> int:
    """Tick ``plan``'s tree from the next tick on (call between two ticks); returns how many leaves were kept.

    ``compile_engine`` False: the runner ticks the new tree with stock py_trees
    (compiling the engine for it would hold the interpreter for tens of ms).
    """
    kept = {id(node) for node, _ in plan.kept}
    for node, parent in plan.kept:
        node.parent = parent
    for node in plan.dropped:
        if node.status == py_trees.common.Status.RUNNING:
            node.stop(py_trees.common.Status.INVALID)
        _unregister(node)
    for node in plan.loaded.root.iterate():
        if id(node) not in kept:
            node.setup(**runner.bindings)
    runner.tree_views = plan.views
    if plan.provenance is not None:
        runner.provenance = plan.provenance
    runner.replace_tree(plan.loaded, compile_engine=compile_engine)
    return len(plan.kept)


def swap(runner: "Runner", loaded: LoadedTree) -> int:
    """Put ``loaded`` in place of the runner's tree, between two ticks, at once; returns how many leaves were kept."""
    return commit_swap(runner, plan_swap(runner.root, loaded))


def _unregister(node: py_trees.behaviour.Behaviour) -> None:
    # A ports leaf lists its one client twice (as its ports' client and among its blackboards).
    for client in {id(c): c for c in node.blackboards}.values():
        try:
            client.unregister(clear=False)
        except KeyError:
            pass


class TreeWatcher:
    """Watches a running tree's files from the reload process; :meth:`poll` (tick thread) commits a valid new tree.

    ``views``: the reload process also makes the monitors' views of a new tree
    (``"groot"``: with Groot2's export; ``"web"``: the page's tree only; None:
    none, the monitors make them at the swap). ``next_tick``: when the next
    tick is due (``time.monotonic()``), for a run at a fixed rate: the
    preparation thread then runs only in the ticks' idle time
    (:class:`IdleSlices`); without it (the simulator, a replay) it runs
    beside the ticks.
    """

    def __init__(self, runner: "Runner", path: str | Path, on_status: Callable[[str], None] | None = None,
                 views: str | None = "groot", next_tick: Callable[[], float | None] | None = None) -> None:
        self.runner = runner
        self.path = Path(path)
        self.on_status = on_status
        self.views = views
        self.status = f"watching {self.path}"
        self.swaps = 0
        self.process: Any = None
        self._reader: Any = None
        self._pending: tuple[Any, ...] | None = None  # a parsed tree waiting for the preparation thread
        self._preparing: threading.Thread | None = None
        self._prepared: SwapPlan | None = None
        self._switch_interval = sys.getswitchinterval()
        self.last_commit_s = 0.0
        self._error: BaseException | None = None
        self._exit_reported = False
        self.next_tick = next_tick
        self.slices: IdleSlices | None = None
        # Taken now, not when the reload process has started (seconds later): a save in between is a change.
        self._mtimes = _stat([str(f) for f in runner.loaded.files])

    def start(self) -> "TreeWatcher":
        from rowpilot.app.helpers import Helper
        from rowpilot.app.monitor.channel import FrameReader, stream_pair

        ours, theirs = stream_pair()
        self.process = Helper("rowpilot.app.reload:reload_main", (str(self.path), self._mtimes, self.views,
                                                                   dict(self.runner.loaded.robot_base)), [theirs],
                              "reload")
        theirs.close()
        self._reader = FrameReader(ours, max_frame=MAX_MESSAGE_BYTES)
        return self

    def close(self) -> None:
        process, self.process = self.process, None
        if self._reader is not None:
            self._reader.sock.close()
        if process is not None:
            process.stop()
        if self.slices is not None:
            self.slices.release()
        if self._preparing is not None:
            self._preparing.join(timeout=10)

    # -- the tick thread -----------------------------------------------------
    def poll(self, runner: Any = None) -> bool:
        """Between two ticks: take what the reload process sent, commit a prepared swap; True if one was committed."""
        self._take_messages()
        if self._preparing is not None and self._preparing.is_alive() and self.slices is not None:
            due = self.next_tick() if self.next_tick is not None else None
            self.slices.grant(due if due is not None else time.monotonic())
        if self._preparing is not None and not self._preparing.is_alive():
            self._preparing = None
            self.slices = None
            if self._error is not None:
                error, self._error = self._error, None
                self._report(f"not reloaded, the running tree goes on: {type(error).__name__}: {error}", error=True)
            elif self._prepared is not None:
                plan, self._prepared = self._prepared, None
                self._commit(plan)
                return True
        if self._pending is not None and self._preparing is None:
            self._start_preparing(*self._pending)
            self._pending = None
        return False

    def _take_messages(self) -> None:
        from rowpilot.app.monitor.channel import FrameError

        if self._reader is None:
            return
        try:
            frames = self._reader.read(READ_PER_POLL)
        except FrameError as exc:
            self._report(f"the reload process sent a bad message ({exc}): no more reloads", error=True)
            self._reader.sock.close()
            self._reader = None
            return
        for frame in frames:
            kind, payload = pickle.loads(frame)  # a word and bytes: the parsed tree is unpickled off the tick
            if kind == "error":
                self._report(f"not reloaded, the running tree goes on: {payload}", error=True)
            elif kind == "ready":
                self._pending = (payload,)  # a later save replaces one still waiting
        if self._reader.eof and not self._exit_reported:
            self._exit_reported = True
            if self.process is not None:
                self._report("the reload process ended: the tree is no longer watched", error=True)

    def _start_preparing(self, payload: bytes) -> None:
        root = self.runner.root
        slices = self.slices = IdleSlices() if self.next_tick is not None else None
        if slices is not None:
            due = self.next_tick()  # type: ignore[misc]
            slices.grant(due if due is not None else time.monotonic())

        def prepare() -> None:
            collecting = gc.isenabled()
            if slices is not None:
                sys.setprofile(slices.hook)  # this thread only
                # A collection cannot stop half-way: none while the tree is built (it makes tens of thousands
                # of objects), one at the end, at the start of an idle time (below).
                gc.disable()
            try:
                handed, views, made = pickle.loads(payload)
                parsed = pickle.loads(handed)
                with preloaded(parsed):
                    loaded = load_tree(self.path, robot_base=_base(self.runner.loaded.robot_base, self.path))
                plan = plan_swap(root, loaded)
                plan.views, plan.provenance = views, made
                self._prepared = plan
            except BaseException as exc:  # noqa: BLE001 - reported by poll(), in the tick thread
                self._error = exc
            finally:
                sys.setprofile(None)
                if slices is not None:
                    slices.fresh()
                    gc.collect(1)  # what the build made: its garbage goes, the new tree stays
                    # ...out of later collections, as run keeps what setup built (gc.freeze before the first tick).
                    gc.freeze()
                    if collecting:
                        gc.enable()
                sys.setswitchinterval(self._switch_interval)

        # Set here, before the thread exists: from its first instruction the tick waits at most 1 ms for the GIL.
        self._switch_interval = sys.getswitchinterval()
        sys.setswitchinterval(PREPARE_SWITCH_INTERVAL)
        self._preparing = threading.Thread(target=prepare, name="tree-prepare", daemon=True)
        self._preparing.start()

    def _commit(self, plan: SwapPlan) -> None:
        started = time.perf_counter()
        kept = commit_swap(self.runner, plan, compile_engine=False)
        took = time.perf_counter() - started
        self.swaps += 1
        self.last_commit_s = took
        how = ", ticked by py_trees until the run restarts" if self.runner.engine_name == "rowpilot" else ""
        self._report(f"reloaded {self.path} ({kept} leaves kept, swap {self.swaps}, {took * 1e3:.1f} ms between "
                     f"two ticks{how})")

    def _report(self, text: str, error: bool = False) -> None:
        self.status = text
        (log.error if error else log.info)("%s", text)
        if self.on_status is not None:
            self.on_status(text)

    def settle(self, timeout: float = 10.0) -> None:
        """Wait for the preparation thread (tests; a run never waits)."""
        if self._preparing is not None:
            self._preparing.join(timeout)


def _stat(files: list[str]) -> dict[str, int]:
    out = {}
    for f in files:
        try:
            out[f] = os.stat(f).st_mtime_ns
        except OSError:
            out[f] = -1
    return out


def _base(robot_base: dict[str, Any], path: str | Path) -> tuple[dict[str, Any], Where] | None:
    """The running tree's robot base (the simulated robot's geometry) for the tree built again."""
    return (dict(robot_base), Where(str(path), 1, 1)) if robot_base else None


def reload_main(path: str, mtimes: dict[str, int], views: str | None, robot_base: dict[str, Any],
                sock: socket.socket) -> None:
    """The reload process: watch the files in ``mtimes`` (path -> st_mtime_ns when the tree was loaded), and send
    each saved version of the tree, parsed, or its error, built on ``robot_base`` as the running one was."""
    import signal

    from rowpilot.app.monitor.channel import write_frame_blocking
    from rowpilot.app.provenance import provenance_of

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the control process's; it ends this one
    sock.setblocking(True)
    parent = os.getppid()
    while os.getppid() == parent:
        time.sleep(POLL_EVERY)
        if _stat(list(mtimes)) == mtimes:
            continue
        time.sleep(POLL_EVERY / 2)  # let a save settle (an editor may write in pieces)
        try:
            with recorded() as parsed:
                loaded = load_tree(path, robot_base=_base(robot_base, path))
            shown = None
            if views is not None:
                from rowpilot.app.monitor.views import tree_views

                shown = tree_views(loaded, groot=views == "groot")
            mtimes = _stat([str(f) for f in loaded.files])
            # The views go on to the monitor as bytes: the tick forwards them without unpickling.
            views_bytes = pickle.dumps(shown, protocol=5) if shown is not None else None
            made = provenance_of(path, parsed, loaded)
            handed = pickle.dumps(parsed, protocol=5)
            if len(handed) > MAX_PARSED_BYTES:
                raise FileError(Where(path, 1, 1), f"the parsed tree is {len(handed):,} bytes, more than a hot reload "
                                f"hands over between ticks ({MAX_PARSED_BYTES:,}); restart the run to use it")
            message: tuple[str, Any] = ("ready", pickle.dumps((handed, views_bytes, made), protocol=5))
        except FileError as exc:
            message = ("error", str(exc))
            mtimes = _stat(list(mtimes))
        except Exception as exc:  # noqa: BLE001 - nothing in a saved file (nor a value that does not pickle) ends it
            message = ("error", f"{type(exc).__name__}: {exc}")
            mtimes = _stat(list(mtimes))
        data = pickle.dumps(message, protocol=5)
        if len(data) > MAX_MESSAGE_BYTES:
            data = pickle.dumps(("error", f"{path}: the parsed tree is {len(data):,} bytes, more than a reload "
                                          f"hands over ({MAX_MESSAGE_BYTES:,})"))
        try:
            write_frame_blocking(sock, data)
        except OSError:
            return  # the control process is gone

