"""Fixtures for the scenario tests: scenario files written beside the repository's trees and captures."""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Callable

import pytest

from .helpers import REPO


@pytest.fixture
def write_scenario(tmp_path: Path) -> Callable[..., Path]:
    """Write a scenario file into tmp_path; ``{repo}`` in the text is the repository's folder."""

    def write(text: str, name: str = "s.scenario.yaml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text).lstrip("\n").replace("{repo}", str(REPO)), encoding="utf-8")
        return path

    return write
