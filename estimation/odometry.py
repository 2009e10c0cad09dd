"""Dead reckoning's arithmetic: the arc a pose follows (tread speeds: the robot model's, estimation/robot.py).

Pure functions of floats, compiled with the simulator (``rowpilot/compiled.py``);
:class:`~rowpilot.behaviours.pose.Localise` integrates them every tick.
"""

from __future__ import annotations

import math

__all__ = ["arc"]


def arc(x: float, y: float, th: float, v: float, w: float, dt: float) -> tuple[float, float, float]:
    """The pose after ``dt`` s at speed ``v`` and turn rate ``w``: an exact arc."""
    if abs(w * dt) < 1e-9:
        return x + v * dt * math.cos(th), y + v * dt * math.sin(th), th
    th2 = th + w * dt
    return (x + v / w * (math.sin(th2) - math.sin(th)), y - v / w * (math.cos(th2) - math.cos(th)),
            math.remainder(th2, math.tau))
