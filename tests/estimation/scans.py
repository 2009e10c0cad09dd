"""Scans of the default field for the estimation tests: ray-cast LIDAR tables and the lines in them."""

from __future__ import annotations

import math

import numpy as np

from rowpilot.estimation.plantlines import PlantLines, find_lines
from rowpilot.estimation.scan import table_points
from rowpilot.sim.field import DEFAULT_FIELD, load_field
from rowpilot.sim.geometry import RayCaster


def table_at(x: float, y: float, heading: float) -> np.ndarray:
    """The LIDAR table (mm, 360 angles) a robot at rest at this pose of default.yaml sees, noise-free."""
    field = load_field(DEFAULT_FIELD)
    caster = RayCaster(field.segments, field.circles, field.lidar.range)
    angles = np.radians(np.arange(360))
    d = caster.cast(np.full(360, x), np.full(360, y), heading + angles)
    return np.where(np.isfinite(d), np.rint(d * 1000.0), 0).astype(np.int32)


def lines_at(x: float, y: float, heading: float, prior: float | None = None, time: float = 0.0) -> PlantLines:
    """The plant lines the one finder sees from this pose of default.yaml (prior: the true rows' direction)."""
    points = table_points(table_at(x, y, heading), np.zeros(360), None)
    guess = -heading if prior is None else prior
    return find_lines(points, math.remainder(guess, math.pi), time=time)
