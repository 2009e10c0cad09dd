"""Fixtures for the sweep tests: spec files written next to copies of the shipped fields and trees."""

from __future__ import annotations

import shutil
import textwrap
from pathlib import Path
from typing import Callable

import pytest

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture
def study(tmp_path: Path) -> Path:
    """A folder with fields/ (the shipped fields) and trees/ (the shipped trees), as a user's study would have."""
    shutil.copytree(REPO / "sim" / "fields", tmp_path / "fields")
    (tmp_path / "trees").mkdir()
    for tree in (REPO / "trees").glob("*.yaml"):
        shutil.copy(tree, tmp_path / "trees" / tree.name)
    return tmp_path


@pytest.fixture
def write_spec(study: Path) -> Callable[..., Path]:
    def write(text: str, name: str = "spec.yaml") -> Path:
        path = study / name
        path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
        return path

    return write
