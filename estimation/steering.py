"""Steering on an aisle's plant lines: the turn rate that brings the robot onto its middle, along it.

One law for every leaf that steers into or along an aisle (``FollowRow``,
the headland turn's ``EnterAisle``, the opt-in ``FollowLines``), so their
gains are one pair of defaults.
"""

from __future__ import annotations

import math

from rowpilot.estimation.plantlines import AisleFit

__all__ = ["LATERAL_GAIN", "HEADING_GAIN", "APPROACH", "PIVOT_RATE", "MIN_PIVOT_RATE", "steer_rate", "lane_rate",
           "approach_rate", "pivot_rate"]

#: rad/s per m of offset and per rad of heading error: critically damped at 1 rad/s for the tank's
#: 0.175 m/s cruise (wn^2 / v and 2 wn).
LATERAL_GAIN, HEADING_GAIN = 5.6, 2.0


def lane_rate(middle: float, heading: float, lateral_gain: float = LATERAL_GAIN,
              heading_gain: float = HEADING_GAIN) -> float:
    """rad/s (left positive) to turn towards a middle ``middle`` m to the left, the lanes ``heading`` rad left."""
    return lateral_gain * middle + heading_gain * heading


#: rad: the steepest a line far off is approached (60 degrees). Nearer than
#: ``APPROACH * HEADING_GAIN / LATERAL_GAIN`` (0.37 m) :func:`approach_rate` is :func:`lane_rate`'s law.
APPROACH = math.pi / 3


def approach_rate(offset: float, heading_error: float, lateral_gain: float = LATERAL_GAIN,
                  heading_gain: float = HEADING_GAIN, approach: float = APPROACH) -> float:
    """rad/s (left positive) towards a line ``offset`` m to the left, the robot ``heading_error`` rad left of it.

    :func:`lane_rate`'s law with the lateral term read as a heading to hold
    and that heading held to ``approach`` off the line: unbounded, a line
    more than ``pi * heading_gain / lateral_gain`` (1.1 m) away asks a
    heading more than a half turn off, and the robot drives in circles
    (real field 100: a target a pitch away, 550 s in the headland).
    """
    want = max(-approach, min(approach, lateral_gain * offset / heading_gain))
    return -heading_gain * math.remainder(heading_error - want, math.tau)


def steer_rate(fit: AisleFit, lateral_gain: float = LATERAL_GAIN, heading_gain: float = HEADING_GAIN,
               bias: float = 0.0) -> float:
    """rad/s to hold the aisle's middle: ``lateral_gain * middle + heading_gain * heading`` (0 with no line);
    with ``bias``, to hold the robot ``bias`` m left of the middle (squeezing past, estimation/recovery.py)."""
    m = fit.middle()
    if m is None:
        return 0.0
    if bias:
        m += bias
    return lane_rate(m, fit.heading, lateral_gain, heading_gain)


#: rad/s: the fastest pivot asked, and the slowest (below it one tread stays in the controller's deadband).
PIVOT_RATE, MIN_PIVOT_RATE = 0.45, 0.25


def pivot_rate(error: float, fastest: float = PIVOT_RATE, slowest: float = MIN_PIVOT_RATE) -> float:
    """rad/s (left positive) to turn on the spot through ``error`` rad: 1.2/s of the error, within slowest..fastest."""
    return math.copysign(max(slowest, min(fastest, 1.2 * abs(error))), error)
