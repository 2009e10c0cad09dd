"""Shared fixtures: where the conformance captures are, and a clean py_trees blackboard per test."""

from __future__ import annotations

import os
from pathlib import Path

import py_trees
import pytest

REPO = Path(__file__).resolve().parents[1]
CONFORMANCE = Path(os.environ.get("ROWPILOT_CONFORMANCE", REPO.parent / "shared" / "conformance"))


@pytest.fixture(autouse=True)
def clean_blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()
    py_trees.blackboard.Blackboard.disable_activity_stream()


@pytest.fixture
def conformance_dir() -> Path:
    if not CONFORMANCE.is_dir():
        if os.environ.get("CI"):
            pytest.fail(f"conformance captures not found at {CONFORMANCE}")
        pytest.skip(f"conformance captures not found at {CONFORMANCE} (set ROWPILOT_CONFORMANCE)")
    return CONFORMANCE
