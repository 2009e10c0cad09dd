"""Helpers shared by the scenario tests."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[3]
CONFORMANCE = REPO / "tests" / "data" / "conformance"


def lines(name: str) -> list[dict[str, Any]]:
    """The lines of a conformance file (capture or the original's trace)."""
    return [json.loads(line) for line in (CONFORMANCE / name).read_text().splitlines()]
