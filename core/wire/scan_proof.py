"""Believe a LIDAR stream only once it is proven to be a scan.

A decoder's checks (a well-formed ASCII packet, RPLIDAR's start and check
bits) pass for a fair share of random bytes: line noise at a wrong baud
decodes into ~100 samples a second at random angles. What random bytes
cannot do is *turn*: :class:`ScanProof` believes samples only while they form
a plausible scan:

- consecutive angles advance in one direction (``direction``: fixed, or
  learned from the first steps), by at most ``max_step`` degrees, with at
  most ``max_back`` of jitter backwards and at most ``max_repeats`` repeats of
  one angle in a row (a stuck encoder repeats one angle);
- a turn (360 degrees of progress) holds ``min_samples..max_samples``
  samples and takes at most ``max_turn_s`` seconds, so the sensor turns at
  a plausible rate;
- with ``start_flags`` (RPLIDAR marks the first sample of each turn), a
  start flag must come exactly once per turn, where the progress reaches
  360 degrees, never in the middle.

A stream is *unproven* until one whole turn has passed these checks; then
that turn's samples are believed (with the times they arrived) and every
following sample is believed as it comes, for as long as the stream keeps
conforming. The first sample that breaks a rule ends the belief, and the
next turn has to prove itself again. The table is written from every
decoded sample, believed or not (the original robot had no proof, and
replaying a capture without a clock must stay byte-exact); only believed
samples are stamped fresh (``rowpilot.core.freshness``).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ScanLimits:
    """What a plausible scan looks like, for one wire format."""

    start_flags: bool  # the format marks the first sample of each turn
    direction: int  # +1 angles increase, -1 decrease, 0 learned from the stream
    max_step: float  # degrees between consecutive samples, in the turn direction
    max_back: float  # degrees of backward jitter tolerated between two samples
    max_repeats: int  # consecutive samples at the very same angle
    min_samples: int  # samples in a turn
    max_samples: int
    max_turn_s: float  # a turn takes at most this long: the sensor spins at >= 1/max_turn_s turns/s


#: The seed's ASCII bridge: one packet per whole degree, either way round (the
#: simulator can turn clockwise), a few missed angles; 960 packets/s at 115200 baud.
ASCII_LIMITS = ScanLimits(start_flags=False, direction=0, max_step=5, max_back=0, max_repeats=2,
                          min_samples=72, max_samples=720, max_turn_s=1.0)
#: RPLIDAR A1/A2 standard scan, in the sensor's own angles (1/64 degree): 2-8 k
#: samples/s at 2-15 turns/s, 130-4000 samples a turn; a start flag per turn. A
#: sensor counts its angles up; the direction is learned all the same, so that
#: the emulator serving a simulated field that turns either way is a scan too.
RPLIDAR_LIMITS = ScanLimits(start_flags=True, direction=0, max_step=10, max_back=1.0, max_repeats=4,
                            min_samples=36, max_samples=8000, max_turn_s=1.0)


class ScanProof:
    """The proof state of one stream: feed it samples in order, get back the believed ones.

    ``sample(angle, start, key, now, believed)`` takes one sample (``angle`` in
    degrees as the sensor counts them, ``start`` its start flag, ``key`` what
    to report for it, ``now`` the clock when it arrived) and appends
    ``(key, arrival_time)`` to ``believed`` for every sample believed by it
    (a whole turn at once when a turn is proven).
    """

    def __init__(self, limits: ScanLimits) -> None:
        self.limits = limits
        self.turns = 0  # turns that passed the checks
        self.breaks = 0  # believed streams that stopped conforming
        self.reset()

    def reset(self) -> None:
        """Forget the stream: the next turn must prove itself (after a stall, a reconnection)."""
        self.locked = False
        self._begin_none()

    def _begin_none(self) -> None:
        self._prev: float | None = None
        self._dir = self.limits.direction
        self._progress = 0.0
        self._n = 0
        self._t0 = 0.0
        self._repeats = 0
        self._pending: list[tuple[int, float]] = []

    def _fail(self) -> None:
        if self.locked:
            self.breaks += 1
            self.locked = False
        self._begin_none()

    def _begin(self, angle: float, key: int, now: float, believed: list[tuple[int, float]]) -> None:
        self._prev = angle
        self._progress = 0.0
        self._n = 1
        self._t0 = now
        self._repeats = 0
        if self.locked:
            believed.append((key, now))
        else:
            self._pending = [(key, now)]

    def sample(self, angle: float, start: bool, key: int, now: float, believed: list[tuple[int, float]]) -> None:
        lim = self.limits
        prev = self._prev
        if prev is None:
            if not lim.start_flags or start:  # with start flags, a turn can only begin at one
                self._begin(angle, key, now, believed)
            return
        step = (angle - prev) % 360.0
        if step > 180.0:
            step -= 360.0
        if self._dir == 0 and step != 0.0:
            # The first step sets the direction (a wrong guess from backward
            # jitter fails within a turn, and the next turn learns again).
            self._dir = 1 if step > 0 else -1
        if self._dir < 0:
            step = -step
        if step == 0.0:
            self._repeats += 1
            ok = self._repeats <= lim.max_repeats
        else:
            self._repeats = 0
            ok = -lim.max_back <= step <= lim.max_step
        if lim.start_flags and start and ok:
            # A new turn begins here: the one it closes must be a whole, plausible turn.
            total = self._progress + step
            if abs(total - 360.0) <= lim.max_step and lim.min_samples <= self._n <= lim.max_samples and now - self._t0 <= lim.max_turn_s:
                self._proven(believed)
            else:
                self._fail()
            self._begin(angle, key, now, believed)
            return
        if ok:
            self._progress += step
            self._n += 1
            ok = self._n <= lim.max_samples and now - self._t0 <= lim.max_turn_s
            if lim.start_flags:
                ok = ok and self._progress <= 360.0 + lim.max_step  # a turn with no start flag
        if not ok:
            self._fail()
            if not lim.start_flags or start:
                self._begin(angle, key, now, believed)
            return
        self._prev = angle
        if self.locked:
            believed.append((key, now))
        else:
            self._pending.append((key, now))
        if not lim.start_flags and self._progress >= 360.0:
            if self._n >= lim.min_samples:
                self._proven(believed)
                self._progress -= 360.0
                self._n = 0
                self._t0 = now
            else:
                self._fail()

    def feed(self, samples: list[tuple[float, bool, int]], now: float, believed: list[tuple[int, float]]) -> None:
        """:meth:`sample` for each ``(angle, start, key)``, with the steady state of a believed scan inline.

        A believed stream's next sample that steps ahead by at most ``max_step``
        within its turn is the common case: a run of them is taken in one loop
        over local variables (the state is written back once, after the run);
        anything else takes :meth:`sample`.
        """
        lim = self.limits
        max_step, max_samples, max_turn_s = lim.max_step, lim.max_samples, lim.max_turn_s
        # Inside a turn: ASCII closes a turn at 360 degrees, RPLIDAR at its next start flag.
        limit = 360.0 if not lim.start_flags else 360.0 + max_step
        closed = not lim.start_flags
        sample, append = self.sample, believed.append
        i, end = 0, len(samples)
        while i < end:
            d, prev = self._dir, self._prev
            # ``now`` and the turn's start are the same for the whole run: its time check is made once.
            if self.locked and d and prev is not None and now - self._t0 <= max_turn_s:
                progress, count, first = self._progress, self._n, i
                while i < end:
                    angle, start, key = samples[i]
                    if start:
                        break
                    step = (angle - prev) % 360.0
                    if step > 180.0:
                        step -= 360.0
                    step *= d
                    ahead = progress + step
                    if not (0.0 < step <= max_step and (ahead < limit if closed else ahead <= limit) and count < max_samples):
                        break
                    progress, count, prev = ahead, count + 1, angle
                    append((key, now))
                    i += 1
                if i > first:
                    self._progress, self._n, self._prev, self._repeats = progress, count, prev, 0
                if i == end:
                    break
            angle, start, key = samples[i]
            sample(angle, start, key, now, believed)
            i += 1

    def steady(self, measurements: list[tuple[int, int]], now: float) -> int:
        """How many leading ``(angle, _)`` measurements a believed stream takes as the steady state of its turn.

        For formats without start flags whose angles are whole degrees (ASCII):
        the run :meth:`feed` takes inline, measured on the decoder's own pairs
        so that no list of samples is built for it. Each of them is believed
        at ``now`` (the caller reports them) and the proof state moves past
        them; the rest goes to :meth:`feed`. 0 when the stream is not
        believed, its turn is overdue or the first measurement leaves the
        steady state.
        """
        lim = self.limits
        d: int = self._dir
        last = self._prev
        if lim.start_flags or lim.max_step >= 180 or not (self.locked and d and last is not None and now - self._t0 <= lim.max_turn_s):
            return 0
        if last is None or last % 1.0 != 0.0:
            return 0  # (not reached: an ASCII stream's angles are whole degrees; feed() takes any other)
        # Native ints and floats (compiled, no Python arithmetic a packet): the angles are whole degrees.
        prev: int = int(last)
        max_step: float = lim.max_step
        max_samples: int = lim.max_samples
        progress: float = self._progress
        count: int = self._n
        k = 0
        for angle, _ in measurements:
            # :meth:`sample`'s step in whole degrees (the ASCII angles are ints): its fold of steps over
            # 180 degrees into negative ones only turns a failed test into another failed test, as a
            # steady step is at most max_step (< 180), and an int step adds to the progress exactly.
            step = (angle - prev) * d % 360
            ahead = progress + step
            if not (0 < step <= max_step and ahead < 360.0 and count < max_samples):
                break
            progress, count, prev = ahead, count + 1, angle
            k += 1
        if k:
            self._progress, self._n, self._prev, self._repeats = progress, count, prev, 0
        return k

    def _proven(self, believed: list[tuple[int, float]]) -> None:
        self.turns += 1
        if not self.locked:
            self.locked = True
            believed.extend(self._pending)
        self._pending = []
