"""Obstacles in the path: stop short of anything the motion asked for would run into.

``ObstacleStop`` sits between the module that chose the goals and
``MotorsOut``. It moves the robot's footprint (grown by a margin) along the
path the goals ask for, over the scan points (estimation/footprint.py): a straight strip, an arc of
the curvature asked (a robot steering away from a plant line is not
driving into it, and a tight arc's swinging tail is seen), or, for a pivot,
the sector it turns through. When a point would be touched within
``stop_gap`` of travel (``pivot_stop`` of turn), it replaces the goals:
driving on a curve that would touch becomes the nearest straighter curve
that is clear (the module's closed loop turns again once past: a headland
turn that steps out round a crate and turns back too soon is held off it),
else a stop; finding another way then is the module's (it reads
``blocked``). Driving resumes by itself when the path is clear again
(``resume_gap`` > ``stop_gap``: a hysteresis) in this scan and the one
before (stopped, the robot has not moved between them, and one scan can
miss what the last saw), so a person who walks away lets the robot go on.
The distance straight ahead is written for the modules that plan around it
(a headland turn passes an obstacle when there is room).
"""

from __future__ import annotations

import math

import numpy as np

from rowpilot.core import keys
from rowpilot.behaviours.base import Leaf, PortInformation, Status
from rowpilot.core.values import Goals
from rowpilot.estimation.footprint import RING_SLACK, arc_distance, first_touch, path_distance, pivot_clearance, pivot_distance
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel

__all__ = ["ObstacleStop", "path_distance", "first_touch", "arc_distance", "pivot_distance", "pivot_clearance",
           "RING_SLACK"]


class ObstacleStop(Leaf):
    """Replace the goals when the motion they ask for would run into something (module docstring).

    The footprint and the motion the goals ask for are the robot model's
    (``robot.length``, ``robot.width``, ``RobotModel.motion``). Driving
    (forward or back) is blocked when the footprint, grown by
    ``margin`` either side, moved along the arc the goals ask for (their
    curvature, :func:`arc_distance`; behind the robot when reversing) would
    touch a scan point within ``stop_gap`` of travel; it resumes when that is
    farther than ``resume_gap``. A pivot (forward goal below
    ``pivot_below``) is blocked when the footprint turning the way asked
    would touch a point within ``pivot_stop`` rad (resumes beyond
    ``pivot_resume``). Blocked driving on a curve becomes the same forward
    goal with the turning goal cut to a fraction of it (``STRAIGHTEN``: 3/4,
    1/2, 1/4, 0) when that path is clear for ``resume_gap``, else a stop.

    Reads: ``goals``, ``points``. Writes: ``goals`` (unchanged, straightened
    or a stop), ``ahead`` (m from the front to the nearest point in the
    straight strip ahead, within ``look``; inf none: what the planners go
    round), ``blocked`` (the robot was stopped). Returns: SUCCESS.

    Args:
        margin: m added to the half width either side.
        stop_gap: m of travel within which a touch stops it (0.2 m clearance plus
            the distance driven on one LIDAR turn's latency and braking).
        resume_gap: m the path must be clear for to drive again.
        look: m ahead of the front it reports obstacles within.
        pivot_below: forward goal below which a motion counts as a pivot.
        pivot_stop: rad of turn within which a touch stops a pivot (a LIDAR turn's
            latency and a scan at the fastest pivot, 0.45 rad/s, with room to spare).
        pivot_resume: rad the pivot must be clear for to turn again.
    """

    STRAIGHTEN = (0.75, 0.5, 0.25, 0.0)  # the fractions of a blocked curve's turning tried, nearest first

    INPUT_PORTS = {"goals": PortInformation(Goals, description="the goals the module asked (replaced when blocked)"),
                   "points": PortInformation(np.ndarray, description="the scan points, robot frame, m")}
    OUTPUT_PORTS = {"ahead": PortInformation(float, description="m from the front to the nearest point straight ahead (inf: none)"),
                    "blocked": PortInformation(bool, description="the motion asked was stopped for an obstacle")}
    WIRING = {"goals": keys.GOALS, "points": keys.SCAN_POINTS, "ahead": keys.OBSTACLE_AHEAD,
              "blocked": keys.OBSTACLE_BLOCKED}

    def __init__(
        self,
        name: str | None = None,
        margin: float = 0.04,
        stop_gap: float = 0.30,
        resume_gap: float = 0.38,
        look: float = 1.2,
        pivot_below: float = 0.2,
        pivot_stop: float = 0.25,
        pivot_resume: float = 0.30,
        robot: RobotModel = DEFAULT_ROBOT,
    ) -> None:
        super().__init__(name or "Obstacle stop")
        if margin < 0 or not 0 < stop_gap < resume_gap <= look:
            raise ValueError("need margin >= 0, 0 < stop_gap < resume_gap <= look")
        if not 0 < pivot_stop < pivot_resume:
            raise ValueError("need 0 < pivot_stop < pivot_resume")
        speed_per_forward, rate_per_turning = robot.speed_per_forward, robot.rate_per_turning
        self.front, self.half_width, self.margin = robot.front, robot.half_width, margin
        self.stop_gap, self.resume_gap, self.look = stop_gap, resume_gap, look
        self.pivot_below, self.pivot_stop, self.pivot_resume = pivot_below, pivot_stop, pivot_resume
        self.speed_per_forward, self.rate_per_turning = speed_per_forward, rate_per_turning
        self._stopped = self._pivot_stopped = False

    def wire(self, remap: dict[str, str] | None = None, namespace: str = "/") -> None:
        super().wire(remap, namespace)
        import py_trees

        self.register_extra("goals_out", self.key_of("goals"), py_trees.common.Access.WRITE)

    def setup(self, **kwargs: object) -> None:
        self._stopped = self._pivot_stopped = False
        self._points: np.ndarray | None = None
        self._check: np.ndarray | None = None  # the points the motions are checked against (module docstring)
        self._ahead = math.inf
        self._clear = "clear"
        self._cache: dict[tuple[float, float], float] = {}  # travel per goals, for the current points
        self.bb.ahead = math.inf
        self.bb.blocked = False

    def _travel(self, goals: Goals) -> float:
        """m (driving) or rad (a pivot) the motion ``goals`` ask for goes before the footprint touches a point."""
        key = (goals.turning, goals.forward)
        if key not in self._cache:
            points = self._check
            assert points is not None
            if abs(goals.forward) < self.pivot_below:
                travel = pivot_distance(points, goals.turning, self.front, self.half_width, self.margin,
                                        self.pivot_resume + 0.05)
            else:
                curvature = goals.turning * self.rate_per_turning / (goals.forward * self.speed_per_forward)
                if goals.forward < 0:  # reversing: the same, mirrored (x -> -x keeps k = rate / signed speed)
                    points = points * np.array([[-1.0], [1.0]])
                travel = arc_distance(points, curvature, self.front, self.half_width, self.margin,
                                      self.resume_gap + 0.05)
            self._cache[key] = travel
        return self._cache[key]

    def _pivot_clear(self, goals: Goals) -> bool:
        limit = self.pivot_resume if self._pivot_stopped else self.pivot_stop
        clear = self._travel(goals) > limit
        self._pivot_stopped = not clear
        return clear

    def update(self) -> Status:
        bb = self.bb
        goals, points = bb.goals, bb.points
        if points is not self._points:  # new points (ScanPoints writes a new array): measure again
            # Stopped, the robot has not moved since the last scan, so that scan's points stand where they
            # were: a motion resumes only when it is clear of both. One scan can miss what the last saw
            # (the table's fresh angles leave a sector out): real field 178's pivot stopped, resumed on
            # such a scan 0.1 s later and touched the canopy it had stopped for.
            stood = self._stopped or self._pivot_stopped
            self._check = points if not stood or self._points is None else np.hstack((points, self._points))
            self._points = points
            self._cache.clear()
            self._ahead = path_distance(points, self.front, self.half_width + self.margin, self.look)
            bb.ahead = self._ahead
            # The message of most ticks, formatted once per scan rather than every tick.
            self._clear = "clear" if math.isinf(self._ahead) else f"nearest {self._ahead:.2f} m ahead"
        out = goals
        if abs(goals.forward) >= self.pivot_below:
            limit = self.resume_gap if self._stopped else self.stop_gap
            travel = self._travel(goals)
            stop = travel <= limit
            why = None  # f"{travel:.2f} m along the path", formatted only for a message that shows it
            if stop and goals.turning != 0:
                for cut in self.STRAIGHTEN:
                    straighter = Goals(goals.turning * cut, goals.forward)
                    if self._travel(straighter) > self.resume_gap:
                        out, stop = straighter, False
                        break
            self._stopped = stop
        elif goals.turning != 0:
            self._stopped = False
            stop = not self._pivot_clear(goals)
            why = "in the pivot's sweep"
        else:
            self._stopped = self._pivot_stopped = stop = False
            why = "standing"
        bb.blocked = stop
        if stop:
            bb.goals_out = Goals(0.0, 0.0)
            if why is None:
                why = f"{travel:.2f} m along the path"
            self.feedback_message = f"stopped: obstacle {why}"
        elif out is not goals:
            bb.goals_out = out
            if why is None:
                why = f"{travel:.2f} m along the path"
            self.feedback_message = f"the curve asked would touch ({why}): straightened to turning {out.turning:.2f}"
        else:
            self.feedback_message = self._clear
        return Status.SUCCESS
