"""py_trees' own test suite (the pinned release, 2.6.0, unchanged; its licence: LICENSE here), ticked
through rowpilot's engine.

Every root ``tick_once()`` and every ``BehaviourTree.tick()`` the suite makes goes to
:class:`rowpilot.engine.Engine`, compiled afresh for the tree as it stands at that tick (the suite
adds and removes children between ticks; the engine's contract is a recompile after a change). The
engine ticks with stock py_trees while py_trees' logging is at DEBUG (so the debug output is
py_trees' own); the suite turns DEBUG on in most tests, so here the level stays at INFO, whatever a
test sets, and every tick is the engine's. ``test_routing.py`` checks the routing itself.

Where it came from: ``pip download --no-binary :all: --no-deps py_trees==2.6.0``, its ``tests/``
folder (``test_*.py``, ``__init__.py``, ``xml/``).
"""

from __future__ import annotations

import types
from typing import Any, Callable, Iterator

import py_trees
import pytest

from rowpilot.engine import Engine

INFO = py_trees.logging.Level.INFO


class _LevelPinned(types.ModuleType):
    """py_trees.logging with ``level`` held at INFO: a test's ``py_trees.logging.level = DEBUG`` is ignored."""

    @property
    def level(self) -> py_trees.logging.Level:
        return INFO

    @level.setter
    def level(self, value: Any) -> None:
        pass


ENGINE_TICKS: list[int] = [0]  # ticks made through the engine in this process (test_routing.py reads it)


def _tick_once(self: py_trees.behaviour.Behaviour) -> None:
    ENGINE_TICKS[0] += 1
    Engine(self, bind=()).tick()


def _tree_tick(self: py_trees.trees.BehaviourTree,
               pre_tick_handler: Callable[[py_trees.trees.BehaviourTree], None] | None = None,
               post_tick_handler: Callable[[py_trees.trees.BehaviourTree], None] | None = None) -> None:
    ENGINE_TICKS[0] += 1
    Engine(self.root, bind=()).tick_tree(self, pre_tick_handler, post_tick_handler)


def pytest_collection_finish(session: pytest.Session) -> None:
    """The suite's modules set DEBUG when they are imported, for the whole session: put the default back once they
    are collected, so that no test elsewhere (a scenario item has no tests/conftest.py fixture) ticks at DEBUG."""
    py_trees.logging.level = INFO


@pytest.fixture(autouse=True)
def through_the_engine(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    # The suite's py_trees.tests.clear_blackboard() rebinds these: put back the dicts the rest of the session holds.
    for name in ("storage", "clients", "metadata"):
        monkeypatch.setattr(py_trees.blackboard.Blackboard, name, getattr(py_trees.blackboard.Blackboard, name))
    monkeypatch.setattr(py_trees.logging, "level", INFO)
    monkeypatch.setattr(py_trees.logging, "__class__", _LevelPinned)
    monkeypatch.setattr(py_trees.behaviour.Behaviour, "tick_once", _tick_once)
    monkeypatch.setattr(py_trees.trees.BehaviourTree, "tick", _tree_tick)
    yield
