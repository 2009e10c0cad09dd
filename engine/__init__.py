"""A tick engine for py_trees trees: py_trees' semantics without its per-tick overheads.

py_trees ticks a tree through one generator per node per tick, formats a debug
string at every tick and stop whether or not logging is on, and resolves every
blackboard access through a client's namespace, access sets and remappings.
For the shipped mission that is ~90 % of a tick (docs/maintainers/performance.md).

:class:`Engine` ticks the same ``Behaviour`` objects with plain functions
compiled once per node (``ticks.py``): the same statuses, ``current_child``
and ``feedback_message``, ``initialise`` / ``update`` / ``terminate`` called
in the same order, the tree's visitors run on the same nodes in the same
order, so ``py_trees.display`` and ``SnapshotVisitor`` work unchanged. It
knows py_trees' composites (Sequence, Selector with and without memory,
Parallel with every policy) and every decorator py_trees ships; any class
whose ``tick`` it does not know is ticked by its own ``tick()`` generator.

Use::

    engine = Engine(tree.root)      # after tree.setup(): binds blackboard ports
    engine.tick()                   # == tree.root.tick_once()
    engine.tick_tree(tree)          # == tree.tick(): handlers and visitors included

Limits (documented, not checked per tick):

- Compile after ``setup()`` and call :meth:`Engine.recompile` after changing
  the tree (adding or removing children, replacing a method on a node).
- ``Behaviour.iterator`` is not renewed by ``stop()`` (py_trees never reads it).
- While py_trees' logging level is DEBUG every tick is a stock py_trees tick,
  so the debug output is py_trees' own.
- A fallback node is ticked as py_trees would tick it; for the tree's visitors
  every node it yields is visited, as in ``BehaviourTree.tick()``.
"""

from __future__ import annotations

from typing import Callable, Iterable

import py_trees
from py_trees.blackboard import Client
from py_trees.common import Status

from rowpilot.engine.bound import BoundClient, bound_view
from rowpilot.engine.codegen import generate
from rowpilot.engine.ticks import Compiled, compile_node

__all__ = ["Engine", "ENGINES", "DEFAULT_ENGINE", "bind_clients", "unbind_clients", "combine_dicts"]

#: The tick paths a Runner offers: this engine, or stock py_trees ticking.
ENGINES = ("rowpilot", "py_trees")
DEFAULT_ENGINE = "rowpilot"

_DEBUG = py_trees.logging.Level.INFO  # levels below this one print debug messages


def bind_clients(root: py_trees.behaviour.Behaviour, attributes: Iterable[str] = ("bb",)) -> int:
    """Replace each node's blackboard client held in ``attributes`` by a bound view; the count bound.

    rowpilot's leaves read and write their ports through ``self.bb``, the
    py_trees ports' client; a bound view of it resolves each port to its
    storage key once (``bound.py``). Call after ``setup()``, which registers
    the keys chosen by parameters.
    """
    count = 0
    for node in root.iterate():
        for attribute in attributes:
            client = vars(node).get(attribute)
            if isinstance(client, Client):
                setattr(node, attribute, bound_view(client))
                count += 1
    return count


def unbind_clients(root: py_trees.behaviour.Behaviour, attributes: Iterable[str] = ("bb",)) -> None:
    """Put the py_trees clients back (after a change of registrations, before rebinding)."""
    for node in root.iterate():
        for attribute in attributes:
            view = vars(node).get(attribute)
            if isinstance(view, BoundClient):
                setattr(node, attribute, view.client)


def combine_dicts(root: py_trees.behaviour.Behaviour) -> None:
    """Give every node a plain (combined) ``__dict__`` with the same attributes, in the same order.

    CPython 3.11 keeps an instance's attributes in a split dict that shares its keys with the class
    and specialises ``node.status = s`` and ``self.x`` reads for it, until something asks for the dict
    itself: ``vars(node)`` (which the engine's compiler and py_trees' tools call) materialises it, and
    the interpreter cannot specialise attribute access on a materialised split dict. Every
    ``status``, ``feedback_message`` and ``self.<attribute>`` of every node then went the generic way,
    about twice as slow (``benchmarks/instructions.py --leaves``: ~200 such stores a tick). A combined
    dict (a copy) is specialised again.
    """
    for node in root.iterate():
        node.__dict__ = dict(vars(node))


class Engine:
    """Ticks ``root`` (and the tree around it) with py_trees' semantics; see the module docstring."""

    def __init__(self, root: py_trees.behaviour.Behaviour, bind: Iterable[str] = ("bb",)) -> None:
        self.root = root
        self._bind = tuple(bind)
        self._visitors: list[py_trees.visitors.VisitorBase] = []
        self.recompile()

    def recompile(self) -> None:
        """Compile again (after the tree changed) and rebind the blackboard views."""
        unbind_clients(self.root, self._bind)
        self.bound = bind_clients(self.root, self._bind)
        self._plain: Compiled = compile_node(self.root)
        self._tick, self.sources = generate(self._plain, self.root)
        self._visiting: Compiled | None = None
        combine_dicts(self.root)


    @property
    def fallbacks(self) -> list[py_trees.behaviour.Behaviour]:
        """Nodes ticked by their own ``tick()`` generator (classes the engine does not know)."""
        return list(self._plain.fallbacks)

    def tick(self) -> Status:
        """Tick the root once, as ``root.tick_once()`` would; returns its status."""
        if py_trees.logging.level < _DEBUG:
            self.root.tick_once()
            return self.root.status
        return self._tick()

    def _visit(self, node: py_trees.behaviour.Behaviour) -> None:
        for visitor in self._visitors:
            node.visit(visitor)

    def tick_tree(
        self,
        tree: py_trees.trees.BehaviourTree,
        pre_tick_handler: Callable[[py_trees.trees.BehaviourTree], None] | None = None,
        post_tick_handler: Callable[[py_trees.trees.BehaviourTree], None] | None = None,
    ) -> None:
        """``BehaviourTree.tick()`` with this engine's tick: handlers, visitors and ``count`` as py_trees has them."""
        if tree.root is not self.root:
            raise RuntimeError("this engine was compiled for another root; make a new Engine for the tree")
        if pre_tick_handler is not None:
            pre_tick_handler(tree)
        for handler in tree.pre_tick_handlers:
            handler(tree)
        for visitor in tree.visitors:
            visitor.initialise()
        if py_trees.logging.level < _DEBUG:
            partial = [v for v in tree.visitors if not v.full]
            for node in self.root.tick():
                for visitor in partial:
                    node.visit(visitor)
        else:
            self._visitors = [v for v in tree.visitors if not v.full]
            if self._visitors:
                if self._visiting is None:
                    self._visiting = compile_node(self.root, hook=self._visit)
                self._visiting.tick()
            else:
                self._tick()
        full = [v for v in tree.visitors if v.full]
        if full:
            for node in self.root.iterate():
                for visitor in full:
                    node.visit(visitor)
        for visitor in tree.visitors:
            visitor.finalise()
        for handler in tree.post_tick_handlers:
            handler(tree)
        if post_tick_handler is not None:
            post_tick_handler(tree)
        tree.count += 1
