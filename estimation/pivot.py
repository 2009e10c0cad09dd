"""A pivot on the spot, closed loop on what the scan measures: the heading, the progress and the slide.

A skid-steer tank pivoting does not turn at the rate its commands say (the
treads scrub: in the MuJoCo world it turns at 0.39 of it), and on a slope it
slides downhill while it pivots (a skidding tread has no sideways grip left).
Dead reckoning alone says the pivot is done when it is not, and never sees
the slide. The pose this control reads is the headland frame's
(``estimation/headland.py``): predicted by the goals, corrected at every scan
by the plant lines (their direction is the heading, their offsets and ends
the position). So the control:

- **turns** at ``pivot_rate`` of the heading error, times a ``boost`` that
  grows while the scans show the heading getting on at less than half the
  rate asked (a stall: gravity, a wheel stuck), up to the full turning goal;
- **holds its place**: the drift from where the pivot began is measured by
  laying each scan's points on the pivot's first scan
  (``estimation/scanmatch.py``), not read off the headland frame's pose: that
  pose moves with every re-fit of the plant lines (sparse single plants'
  line ends and offsets wander a few cm a scan while the robot stands), the
  points only with the robot. A measurement is carried to the present by the
  motion the goals asked since (the odometry; along a direction the scan
  barely sees, such as along continuous plant lines whose ends are few
  points, ``observed``, the odometry alone), and the drift is the median
  of the last ``window`` so carried; it counts only once ``agree`` of them
  lie within half the deadband of it (consecutive scans and the odometry
  agree: one scan's jump never moves the robot). Once that drift passes
  ``deadband`` m, it stops turning and drives the drift along its heading
  back, straight (a tank moves only along its heading; a skidding tread has
  no grip to spare, a rolling one has), until under half the deadband is
  left along the heading, then turns on (a slide across the heading comes
  into reach as the heading turns). Within the deadband a scan's small
  corrections do not make the robot shuffle. A drive back that something
  stops (``step``'s ``blocked``: a raised bed's end face a few cm ahead,
  the robot having slid towards it) is not asked again the same way until
  the heading has turned ``unblock`` on: it turns on, the slide bound
  still counting;
- **is done** only when a scan taken after the heading came within
  ``tolerance``, the robot standing, confirms it (else it turns on);
- **has slid** when the (agreed) drift passes ``slide`` m, or when turning and
  holding its place have got the heading no ``gain`` nearer in ``patience``
  s (each burst of turning slides it, and driving back undoes the turn; the
  time ObstacleStop holds it does not count: held, it has not slid):
  the caller stops and says so (the tree calls for help) rather than carry
  the turn on from a place it did not choose, or shuffle for ever.

Nothing here is a constant of a field or a world: the bounds are the
caller's (a leaf's parameters), the rates the robot model's.
"""

from __future__ import annotations

import itertools
import math
from typing import Any, Callable, Generator, NamedTuple

import numpy as np

from rowpilot.core.values import Goals
from rowpilot.estimation.headland import HeadlandPose
from rowpilot.estimation.plantlines import median
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel
from rowpilot.estimation.scanmatch import Match, Matching, Reference, reference_steps
from rowpilot.estimation.steering import MIN_PIVOT_RATE, PIVOT_RATE, pivot_rate

__all__ = ["PivotStep", "PivotControl"]


class PivotStep(NamedTuple):
    """One tick of a pivot: the goals to ask, and where it stands."""

    goals: Goals
    state: str  # "turning", "holding" (driving back to its place), "settling" (within tolerance, waiting
    # for a scan to confirm), "faced", "slid"
    error: float  # rad still to turn
    drift: float  # m from where the pivot began, as the scans measure it (0 until they agree)
    boost: float  # the turning goal's multiplier (1: as the model says)


class PivotControl:
    """The pivot's control, from ``start`` to ``faced`` or ``slid`` (the module docstring).

    ``observe`` each new scan's points (the drift's measurement), ``step``
    every tick (the goals).

    ``budget``: the scan match's steps a tick (each a reference block or one
    ICP iteration, at most ``scanmatch.MAX_POINTS`` by
    ``scanmatch.MATCH_REFERENCE`` distances; :mod:`~rowpilot.estimation.scanmatch`).
    With a budget, ``observe`` only queues a scan and each ``step`` advances
    its match that many steps, so no tick pays for a whole match; the
    measurement, when done, is the scan's (carried from the odometry at the
    scan, not at the step it was done in). A scan that comes while one is
    still being matched is not matched (``skipped`` counts them). The answer
    depends only on the scans and the ticks, never on the wall clock. None:
    each scan matched whole in its ``observe``.
    """

    def __init__(self, robot: RobotModel = DEFAULT_ROBOT, tolerance: float = math.radians(1.72),
                 fastest: float = PIVOT_RATE, slowest: float = MIN_PIVOT_RATE, slide: float = 0.3,
                 deadband: float = 0.05, max_hold: float = 0.5, stall: float = 2.0,
                 patience: float = 20.0, gain: float = math.radians(5.0), window: int = 5, agree: int = 3,
                 observed: float = 0.2, budget: int | None = None, unblock: float = math.radians(20.0)) -> None:
        if not 0 < slowest <= fastest or tolerance <= 0 or slide <= deadband or deadband <= 0:
            raise ValueError("need 0 < slowest <= fastest, tolerance > 0, 0 < deadband < slide")
        if not 0 < max_hold <= 1 or stall <= 0 or patience <= 0 or gain <= 0:
            raise ValueError("need max_hold in (0, 1], stall > 0, patience > 0, gain > 0")
        if not 1 <= agree <= window:
            raise ValueError("need 1 <= agree <= window")
        if unblock <= 0:
            raise ValueError("need unblock > 0")
        if budget is not None and budget < 1:
            raise ValueError("need budget >= 1 (or None)")
        self.budget = budget
        self.skipped = 0  # scans not matched: they came while another was being matched
        self.patience, self.gain = patience, gain
        self.robot = robot
        self.tolerance, self.fastest, self.slowest = tolerance, fastest, slowest
        self.slide, self.deadband, self.max_hold, self.stall = slide, deadband, max_hold, stall
        self.window, self.agree, self.observed = window, agree, observed
        self.unblock = unblock
        self.start(HeadlandPose(0.0, 0.0, 0.0), 0.0)

    def start(self, pose: HeadlandPose, now: float) -> None:
        """A new pivot from ``pose`` (its place is held) at clock time ``now``."""
        self.anchor = (pose.s, pose.c)
        self.boost = 1.0
        self._settled_at: float | None = None  # clock time the heading came within tolerance
        self._mark: tuple[float, float] | None = None  # (clock time, |error|) at the scan the progress is counted from
        self._asked = 0.0  # rad the turning goals asked since the mark (the model's rate)
        self._last: float | None = None
        self._scan: float | None = None  # the last scan counted
        self._rate = 0.0
        self._speed = 0.0  # m/s the last goals asked (the odometry)
        self._holding = False  # driving back to the place (the module docstring)
        self._best: tuple[float, float] | None = None  # (|error|, clock time) of the last gain of ``gain``
        self.hold_here()

    def hold_here(self) -> None:
        """The place to hold is where the robot is now (a new pivot, or a creep past something ended)."""
        self._reference: tuple[Reference, float] | None = None  # the first scan, and its heading psi
        self._odo = (0.0, 0.0)  # m the goals asked moved the robot since the reference scan (s, c)
        self._seen: list[tuple[float, float, float, float]] = []  # the last measurements: (ds, dc) and the odometry then
        self._agreed: tuple[float, float, float, float] | None = None  # the last drift the scans agreed on, likewise
        self._holding = False
        self._held = 0.0  # the sign of the drive back the last step asked (0: none)
        self._stopped: tuple[float, float] | None = None  # (sign, |error|) of a drive back something stopped
        # the scan match under way: its steps, and what takes its answer
        self._job: tuple[Generator[None, None, Any], Callable[[Any], Match | None]] | None = None

    def observe(self, points: np.ndarray, psi: float) -> Match | None:
        """Measure the drift from a new scan's ``points`` ((2, n), robot frame) at heading ``psi`` (the
        pose's): the first scan of the pivot is the reference. The match, with no ``budget``; else None
        (the match is queued, and ``step`` advances it), as when this scan does not match the reference."""
        if self._job is not None:
            self.skipped += 1  # one match at a time: its steps are bounded a tick, so a scan may wait its turn
            return None
        if self._reference is None:
            if points.shape[1] >= 10:
                # the odometry counts from this scan, though its reference may be ready only some ticks on
                self._odo, self._seen = (0.0, 0.0), []
                self._job = (reference_steps(points), lambda ref: self._referenced(ref, psi))
        else:
            ref, psi0 = self._reference
            # the guess: the drift the scans last agreed on, carried to now, else the odometry alone; never the
            # last scan's alone (one scan off along the lines, where little holds a match, would hold the next
            # there), nor the odometry alone once they have agreed (sliding on, that would be a slide behind)
            self.drift()
            ds, dc = self._carried(self._agreed) if self._agreed is not None else self._odo
            c0, s0 = math.cos(psi0), math.sin(psi0)
            guess = (c0 * ds + s0 * dc, -s0 * ds + c0 * dc, psi - psi0)  # the drift in the reference scan's robot frame
            odo = self._odo  # the odometry at this scan: the measurement is carried on from here
            self._job = (Matching(ref, points, guess).steps(), lambda match: self._measured(match, guess, psi0, odo))
        return self._work(None) if self.budget is None else None

    def _work(self, steps: int | None) -> Match | None:
        """Advance the match under way ``steps`` steps (None: to its end); its answer once it is done."""
        assert self._job is not None
        job, done = self._job
        try:
            for _ in (range(steps) if steps is not None else itertools.count()):
                next(job)
        except StopIteration as end:
            self._job = None
            return done(end.value)
        return None

    def _referenced(self, ref: Reference, psi: float) -> None:
        self._reference = (ref, psi)

    def _measured(self, match: Match | None, guess: tuple[float, float, float], psi0: float,
                  odo: tuple[float, float]) -> Match | None:
        """A match's answer as a measurement of the drift (at its scan, the odometry then ``odo``)."""
        if match is None:
            return None
        mx, my = match.dx, match.dy
        if match.observed < self.observed:
            # a direction the scan barely sees (along continuous plant lines: only their ends tell, and
            # where the last ray hit an end moves with the heading): the odometry's guess stands there
            wx, wy = match.weak
            off = (mx - guess[0]) * wx + (my - guess[1]) * wy
            mx, my = mx - off * wx, my - off * wy
        c0, s0 = math.cos(psi0), math.sin(psi0)
        ds, dc = c0 * mx - s0 * my, s0 * mx + c0 * my
        self._seen = (self._seen + [(ds, dc, *odo)])[-self.window:]
        return match

    def _carried(self, seen: tuple[float, float, float, float]) -> tuple[float, float]:
        """A measurement carried to now by the odometry since it."""
        ds, dc, os_, oc = seen
        return ds + self._odo[0] - os_, dc + self._odo[1] - oc

    def drift(self) -> tuple[float, float] | None:
        """The drift (ds, dc) m the last scans agree on, carried to now; None until ``agree`` of them do."""
        if len(self._seen) < self.agree:
            return None
        now = [self._carried(m) for m in self._seen]
        mid = (median([d[0] for d in now]), median([d[1] for d in now]))
        near = sum(math.hypot(d[0] - mid[0], d[1] - mid[1]) <= 0.5 * self.deadband for d in now)
        if near < self.agree:
            return None
        self._agreed = (mid[0], mid[1], *self._odo)
        return mid

    def step(self, pose: HeadlandPose, heading: float, now: float, scan: float | None,
             blocked: bool = False) -> PivotStep:
        """The goals for this tick: turn to ``heading`` (frame rad); ``scan`` the clock time of the
        last scan the pose was corrected by (None: none yet); ``blocked``: the last step's goals were
        stopped for an obstacle."""
        held, self._held = self._held, 0.0
        if self._last is not None:
            dt = max(0.0, now - self._last)
            self._asked += abs(self._rate) * dt
            self._odo = (self._odo[0] + self._speed * dt * math.cos(pose.psi),
                         self._odo[1] + self._speed * dt * math.sin(pose.psi))
        self._last = now
        self._speed = 0.0
        if self._job is not None and self.budget is not None:
            self._work(self.budget)  # the queued scan's match, a bounded share a tick
        err = math.remainder(heading - pose.psi, math.tau)
        measured = self.drift()
        ds, dc = measured if measured is not None else (0.0, 0.0)
        drift = math.hypot(ds, dc)
        if self._best is None or abs(err) <= self._best[0] - self.gain:
            self._best = (abs(err), now)
        elif blocked:
            # Held by ObstacleStop, the pivot is not getting nowhere by itself: the patience waits (the
            # recovery's stuck count calls for help for the obstacle, and says so; "slid" said it of a
            # pivot a crate held: 13 calls of the 200 real fields).
            self._best = (self._best[0], now)
        if drift > self.slide or (abs(err) > self.tolerance and now - self._best[1] > self.patience):
            self._rate = 0.0
            return PivotStep(Goals(0.0, 0.0), "slid", err, drift, self.boost)
        along = ds * math.cos(pose.psi) + dc * math.sin(pose.psi)  # m ahead of where the pivot began
        if drift > self.deadband and abs(along) > 0.5 * self.deadband:
            self._holding = True
        elif abs(along) <= 0.5 * self.deadband:
            self._holding = False
        if blocked and held:
            self._stopped = (held, abs(err))
        if self._stopped is not None and abs(err) < self._stopped[1] - self.unblock:
            self._stopped = None  # turned on far enough: the way back is another
        back = self._hold(along)
        if self._holding and not (self._stopped is not None and math.copysign(1.0, back) == self._stopped[0]):
            # Back to the place, straight: no turning (its skid would leave the treads no grip).
            self._rate, self._settled_at, self._mark = 0.0, None, None
            goals = Goals(0.0, back)
            self._speed = self.robot.motion(goals)[0]
            self._held = math.copysign(1.0, back)
            return PivotStep(goals, "holding", err, drift, self.boost)
        if abs(err) <= self.tolerance:
            self._rate = 0.0
            if self._settled_at is None:
                self._settled_at = now
            if scan is not None and scan > self._settled_at:
                return PivotStep(Goals(0.0, 0.0), "faced", err, drift, self.boost)
            return PivotStep(Goals(0.0, 0.0), "settling", err, drift, self.boost)
        self._settled_at = None
        self._progress(abs(err), now, scan)
        rate = pivot_rate(err, self.fastest, self.slowest) * self.boost
        turning = self.robot.turning_for(rate)
        self._rate = self.robot.motion(Goals(turning, 0.0))[1]
        return PivotStep(Goals(turning, 0.0), "turning", err, drift, self.boost)

    def _hold(self, along: float) -> float:
        """The forward goal that drives ``along`` m (ahead of the place) back: ``max_hold``, not a
        share of the drift (a small goal would fall in the motor controller's deadband)."""
        return -math.copysign(self.max_hold, along)

    def _progress(self, error: float, now: float, scan: float | None) -> None:
        """Grow the boost when the scans show less than half the turn asked since ``stall`` s ago."""
        if scan is None or scan == self._scan:
            return  # between scans the pose is dead reckoning: only a scan measures progress
        self._scan = scan
        if self._mark is None:
            self._mark, self._asked = (now, error), 0.0
            return
        since, was = self._mark
        if now - since < self.stall:
            return
        if was - error < 0.5 * self._asked:
            limit = self.robot.rate_per_turning / max(self.fastest, 1e-9)  # the full turning goal at the fastest rate
            self.boost = min(limit, self.boost * 1.5)
        self._mark, self._asked = (now, error), 0.0
