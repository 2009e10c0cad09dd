"""Fixtures for the simulator tests: a small walled field (``write_field`` is tests/support/files.py's)."""

from __future__ import annotations

import pytest

from rowpilot.sim.field import Field, load_field

# Two short beds, noise off, and a wall (a box) across the far headland:
# a robot started at x = 1.5 facing +x sees the wall 1 m ahead and nothing else
# in front of it (the plant lines end at x = 1.0, behind it).
WALL = """
beds: {count: 2, width: 0.8, length: 1.0}
aisle_width: 0.9
headland: 3.0
plants: {layout: edges}
obstacles:
  - {name: wall, box: [2.5, -5.0, 2.6, 5.0]}
start: {x: 1.5, y: 0.0, heading: 0}
home: {x: -1.0, y: 0.0}
lidar: {noise: 0, dropout: 0, missed: 0}
"""


@pytest.fixture
def wall_field(write_field) -> Field:
    return load_field(write_field(WALL, "wall.yaml"))
