"""Leaves that misbehave on purpose, for the run tests (tree files name them as tests.support.leaves:Name)."""

from __future__ import annotations

import time

import py_trees


class Boom(py_trees.behaviour.Behaviour):
    """Raises on tick ``after``: a bug in a leaf."""

    def __init__(self, name: str | None = None, after: int = 10) -> None:
        super().__init__(name=name or type(self).__name__)
        self.after = after
        self.ticks = 0

    def update(self) -> py_trees.common.Status:
        self.ticks += 1
        if self.ticks >= self.after:
            raise RuntimeError("a leaf failed")
        return py_trees.common.Status.SUCCESS


class Nap(py_trees.behaviour.Behaviour):
    """Sleeps ``seconds`` once, on tick ``at``: a tick that overruns badly."""

    def __init__(self, name: str | None = None, at: int = 10, seconds: float = 0.5) -> None:
        super().__init__(name=name or type(self).__name__)
        self.at = at
        self.seconds = seconds
        self.ticks = 0

    def update(self) -> py_trees.common.Status:
        self.ticks += 1
        if self.ticks == self.at:
            time.sleep(self.seconds)
        return py_trees.common.Status.SUCCESS
