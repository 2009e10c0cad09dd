"""Hot reload: a tree file saved while the robot runs is re-validated and, if valid, swapped in between two ticks.

:class:`TreeWatcher` polls the modification times of every file the running
tree was built from (the mission and its subtrees) on a thread of its own and
loads a changed tree there, so the tick loop never waits for YAML. The tick
thread calls :meth:`TreeWatcher.poll` between ticks; a valid new tree is
swapped in with :func:`swap`, an invalid one leaves the running tree alone and
its ``file:line:col`` error is kept in :attr:`TreeWatcher.status` for the
live view and logged once.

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

import logging
import threading
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import py_trees

from rowpilot.trees import LoadedTree, load_tree
from rowpilot.core.yamlfile import FileError

if TYPE_CHECKING:
    from rowpilot.app.runner import Runner

log = logging.getLogger("rowpilot.app.reload")

#: Seconds between two looks at the files' modification times.
POLL_EVERY = 0.25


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


def swap(runner: "Runner", loaded: LoadedTree) -> int:
    """Put ``loaded`` in place of the runner's tree, between two ticks; returns how many leaves were kept."""
    old = _paths(runner.root)
    new = _paths(loaded.root)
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
        previous.parent = parent
        kept.add(id(previous))
        _unregister(fresh)
    for key, node in old.items():
        if id(node) not in kept:
            if node.status == py_trees.common.Status.RUNNING:
                node.stop(py_trees.common.Status.INVALID)
            _unregister(node)
    for node in loaded.root.iterate():
        if id(node) not in kept:
            node.setup(**runner.bindings)
    runner.replace_tree(loaded)
    return len(kept)


def _unregister(node: py_trees.behaviour.Behaviour) -> None:
    # A ports leaf lists its one client twice (as its ports' client and among its blackboards).
    for client in {id(c): c for c in node.blackboards}.values():
        try:
            client.unregister(clear=False)
        except KeyError:
            pass


class TreeWatcher:
    """Watches a running tree's files; :meth:`poll` (in the tick thread) swaps in a valid new version."""

    def __init__(self, runner: "Runner", path: str | Path, on_status: Callable[[str], None] | None = None) -> None:
        self.runner = runner
        self.path = Path(path)
        self.on_status = on_status
        self.status = f"watching {self.path}"
        self.swaps = 0
        self._ready: LoadedTree | None = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._mtimes = self._stat(runner.loaded.files)
        self._thread = threading.Thread(target=self._watch, name="tree-watcher", daemon=True)

    def start(self) -> "TreeWatcher":
        self._thread.start()
        return self

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)

    @staticmethod
    def _stat(files: list[Path]) -> dict[Path, float]:
        out = {}
        for f in files:
            try:
                out[f] = f.stat().st_mtime_ns
            except OSError:
                out[f] = -1
        return out

    def _watch(self) -> None:
        while not self._stop.wait(POLL_EVERY):
            if self._stat(list(self._mtimes)) == self._mtimes:
                continue
            # Wait until a save has settled (an editor may write in pieces).
            self._stop.wait(POLL_EVERY / 2)
            try:
                loaded = load_tree(self.path)
            except FileError as exc:
                self._mtimes = self._stat(list(self._mtimes))
                self._report(f"not reloaded, the running tree goes on: {exc}", error=True)
                continue
            except Exception as exc:  # noqa: BLE001 - nothing in a saved file may end the run
                self._mtimes = self._stat(list(self._mtimes))
                self._report(f"not reloaded, the running tree goes on: {type(exc).__name__}: {exc}", error=True)
                continue
            self._mtimes = self._stat(loaded.files)
            with self._lock:
                self._ready = loaded

    def _report(self, text: str, error: bool = False) -> None:
        self.status = text
        (log.error if error else log.info)("%s", text)
        if self.on_status is not None:
            self.on_status(text)

    def poll(self, runner: Any = None) -> bool:
        """Swap in a tree that loaded since the last call (call between ticks); True if one was swapped."""
        with self._lock:
            loaded, self._ready = self._ready, None
        if loaded is None:
            return False
        kept = swap(self.runner, loaded)
        self.swaps += 1
        self._report(f"reloaded {self.path} ({kept} leaves kept, swap {self.swaps})")
        return True
