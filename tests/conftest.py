"""Shared fixtures: where the conformance captures are, and a clean py_trees blackboard per test."""

from __future__ import annotations

import os
from pathlib import Path

import py_trees
import pytest

from tests.support.devices import devices  # noqa: F401  (the emulated-device fixture, for every folder)
from tests.support.files import write_field  # noqa: F401  (field files in a test's folder)

REPO = Path(__file__).resolve().parents[1]
# Copied from shared/conformance/ so a fresh clone runs every conformance test.
CONFORMANCE = Path(os.environ.get("ROWPILOT_CONFORMANCE", REPO / "tests" / "data" / "conformance"))


@pytest.fixture(autouse=True)
def clean_blackboard():
    """A clean blackboard, and py_trees' logging at its default, for every test: nothing carries over.

    (py_trees' own test modules set DEBUG when they are imported, at collection, for the whole session.)"""
    level = py_trees.logging.level
    py_trees.logging.level = py_trees.logging.Level.INFO
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()
    py_trees.blackboard.Blackboard.disable_activity_stream()
    py_trees.logging.level = level


@pytest.fixture
def conformance_dir() -> Path:
    if not any(CONFORMANCE.glob("*.capture.jsonl")):
        pytest.fail(f"conformance captures not found at {CONFORMANCE}")
    return CONFORMANCE

