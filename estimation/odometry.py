"""Dead reckoning's arithmetic: tread speeds from servo commands, and the arc a pose follows.

Pure functions of floats, compiled with the simulator (``rowpilot/compiled.py``);
:class:`~rowpilot.behaviours.pose.Localise` integrates them every tick.
"""

from __future__ import annotations

import math

from rowpilot.core.values import MotorCommand

__all__ = ["tread_speeds", "arc"]


def tread_speeds(cmd: MotorCommand | tuple[int, int], neutral: float, span: float,
                 deadband: tuple[float, float] | None, tread_speed: float) -> tuple[float, float]:
    """(left, right) tread speeds in m/s for two servo commands: the original's formula inverted."""
    out = []
    for c in cmd:
        if deadband is not None and deadband[0] <= c <= deadband[1]:
            out.append(0.0)
            continue
        p = (neutral - c) / span
        out.append(max(-1.0, min(1.0, p)) * tread_speed)
    return out[0], out[1]


def arc(x: float, y: float, th: float, v: float, w: float, dt: float) -> tuple[float, float, float]:
    """The pose after ``dt`` s at speed ``v`` and turn rate ``w``: an exact arc."""
    if abs(w * dt) < 1e-9:
        return x + v * dt * math.cos(th), y + v * dt * math.sin(th), th
    th2 = th + w * dt
    return (x + v / w * (math.sin(th2) - math.sin(th)), y - v / w * (math.cos(th2) - math.cos(th)),
            math.remainder(th2, math.tau))
