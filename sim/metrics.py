"""What a run did, measured from the true pose: aisles, headland turns, clearance, tracking error.

Regions: the strip between the plant lines of aisle ``k`` (for 0 <= x <=
length) is "aisle k"; beyond the bed ends are the two headlands (``start``
side x < 0, ``far`` side x > length); anything else inside the field bounds
is "beds" (over a bed or beside the outer ones), and outside them "out".

- An aisle is **completed** when the robot leaves it through the end
  opposite the one it entered by (the start pose counts as entering by the
  nearer end).
- A **headland turn** is attempted each time the robot leaves an aisle into a
  headland (not when GoHome drives it out); it is **completed** when the next
  aisle the robot enters is a neighbour of the one it left, entered from that
  same headland.
- **Cross-track error** is ``y`` minus the aisle's centre line, over every
  tick the robot moved in an aisle; **heading error** is the heading against
  the direction the aisle is being driven. Both are also given for the
  aisle's interior (more than ``interior`` m from either end), where a row
  follower has settled.
- A **go-home episode** (:class:`GoHomeEpisodes`) runs from the tick GoHome
  first runs until a module other than GoHome and Idle runs again (Idle, an
  arm busy or a fault, does not end it). The robot **stopped at home** if it
  was at rest (``REST_S`` or longer, the pose still) when the go-home flag
  cleared, or at the end of the run if the flag never cleared: it waits
  while the flag is raised. ``arrived_s`` is when that rest began and
  ``stop_error_m`` how far the reference point was from the field's home;
  both are null if the robot was moving then. ``left_s`` is when it moved
  again; ``resumed_aisle`` the aisle it was in when the episode ended (null
  if not in an aisle, or never ended), to compare with ``from_aisle``, the
  aisle it was in (or last in) when the episode began. A resume needs a
  trip: an episode that ends with the robot never farther than ``TRIP_M``
  from where it began (pinned against a plant, say, as the original's GoHome
  leaves it) did not go home and come back, so ``resumed_s`` and
  ``resumed_aisle`` are null and it is not ``resumed_in_aisle_left``;
  ``ended_s`` is when another module ran again, and ``farthest_m`` how far
  from its start the robot got during the episode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from dataclasses import field as _field
from typing import Any

from typing import TYPE_CHECKING

from rowpilot.sim.field import Field

if TYPE_CHECKING:
    from rowpilot.sim.world import World

INTERIOR = 1.0  # m from the bed ends
REST_S = 0.5  # s the pose must be still to count as stopped at home
NEAR_HOME_M = 1.0  # m: a rest farther from home than this is not a stop at home, in the summary's words
TRIP_M = 0.5  # m: an episode whose robot never got this far from where it began made no trip to resume from
GO_HOME_FLAGS = ("basketFull", "batteryLow", "goHomeRequest")
_STILL_M = 2e-4  # m per tick: a pose that moves less is at rest (cruise moves 1.8 mm a tick at 100 Hz)
_STILL_RAD = 5e-4  # rad per tick


@dataclass
class Episode:
    flag: str
    start: float
    from_aisle: int | None
    start_pose: tuple[float, float, float]
    arrived: float | None = None
    stop_at: tuple[float, float] | None = None
    cleared: float | None = None  # when the flag cleared (None: never)
    left: float | None = None
    end: float | None = None
    resumed_aisle: int | None = None
    resume_pose: tuple[float, float, float] | None = None
    farthest: float = 0.0  # m: the farthest the robot got from start_pose during the episode
    ended_by: str | None = None  # the module whose run ended the episode

    def to_json(self, home: tuple[float, float]) -> dict[str, Any]:
        def r(v: float | None, digits: int = 2) -> float | None:
            return None if v is None else round(v, digits)

        err = None if self.stop_at is None else math.hypot(self.stop_at[0] - home[0], self.stop_at[1] - home[1])
        back = None
        resumed = self.end is not None and self.farthest >= TRIP_M  # a trip, then back to work
        if resumed and self.resume_pose is not None:
            back = math.hypot(self.resume_pose[0] - self.start_pose[0], self.resume_pose[1] - self.start_pose[1])
        aisle = self.resumed_aisle if resumed else None
        return {
            "flag": self.flag, "start_s": r(self.start), "arrived_s": r(self.arrived), "stop_error_m": r(err, 3),
            "left_s": r(self.left), "resumed_aisle": aisle, "from_aisle": self.from_aisle,
            "resumed_s": r(self.end) if resumed else None, "ended_s": r(self.end), "ended_by": self.ended_by,
            "flag_cleared_s": r(self.cleared),
            "resume_offset_m": r(back, 3), "farthest_m": r(self.farthest, 3),
            "resumed_in_aisle_left": resumed and aisle is not None and aisle == self.from_aisle,
        }


class GoHomeEpisodes:
    """Go-home episodes from the true trail (the module docstring has the definitions).

    ``update(t, x, y, heading, module, flags, aisle, last_aisle)`` once a
    tick with the pose after the tick; ``episodes`` holds them, the last one
    perhaps still open; ``finish(t)`` closes the books at the end of a run.
    """

    def __init__(self, home: tuple[float, float], rest: float = REST_S) -> None:
        self.home = home
        self.rest = rest
        self.episodes: list[Episode] = []
        self._open: Episode | None = None
        self._prev: tuple[float, float, float] | None = None
        self._still_since: float | None = None  # time of the first still tick of the current rest
        self._last_t = 0.0
        self._rest_before: tuple[float | None, tuple[float, float, float] | None, float] = (None, None, 0.0)

    def update(self, t: float, x: float, y: float, heading: float, module: str | None,
               flags: frozenset[str], aisle: int | None, last_aisle: int | None) -> None:
        prev = self._prev
        moved = prev is None or (abs(x - prev[0]) + abs(y - prev[1]) > _STILL_M
                                 or abs(math.remainder(heading - prev[2], math.tau)) > _STILL_RAD)
        # The flags were read at the start of this tick, before its motion: a flag that clears
        # now is judged against the rest as it stood at the end of the previous tick.
        self._rest_before = (self._still_since, prev, self._last_t)
        self._prev = (x, y, heading)
        if moved:
            self._still_since = None
        elif self._still_since is None:
            self._still_since = self._last_t  # still since the end of the previous tick
        ep = self._open
        if ep is None:
            if module == "GoHome":
                raised = [f for f in GO_HOME_FLAGS if f in flags]
                ep = Episode(raised[0] if raised else "?", t, aisle if aisle is not None else last_aisle, (x, y, heading))
                self.episodes.append(ep)
                self._open = ep
            self._last_t = t
            return
        far = math.hypot(x - ep.start_pose[0], y - ep.start_pose[1])
        if far > ep.farthest:
            ep.farthest = far
        if module not in ("GoHome", "Idle"):
            ep.end, ep.resumed_aisle, ep.resume_pose, ep.ended_by = t, aisle, (x, y, heading), module
            if ep.cleared is None:
                ep.cleared = t
                self._judge(ep, *self._rest_before)
            self._open = None
        else:
            if ep.cleared is None and ep.flag not in flags:
                ep.cleared = t
                self._judge(ep, *self._rest_before)
            if ep.arrived is not None and ep.left is None and moved:
                ep.left = t
        self._last_t = t

    def _judge(self, ep: Episode, since: float | None, pose: tuple[float, float, float] | None, t: float) -> None:
        """The flag cleared (or the run ended) at ``t``: at rest long enough there = stopped at home."""
        if since is not None and pose is not None and t - since >= self.rest - 1e-9:
            ep.arrived = max(since, ep.start)  # at rest since before the flag: it was there already
            ep.stop_at = (pose[0], pose[1])

    def finish(self, t: float) -> None:
        ep = self._open
        if ep is not None and ep.cleared is None and ep.arrived is None:
            self._judge(ep, self._still_since, self._prev, t)

    def to_json(self) -> list[dict[str, Any]]:
        return [e.to_json(self.home) for e in self.episodes]


@dataclass
class _Stats:
    n: int = 0
    sq: float = 0.0
    peak: float = 0.0

    def add(self, v: float) -> None:
        self.n += 1
        self.sq += v * v
        a = abs(v)
        if a > self.peak:
            self.peak = a

    def summary(self, scale: float, digits: int = 1) -> dict[str, Any]:
        if not self.n:
            return {"rms": None, "max": None, "samples": 0}
        return {"rms": round(math.sqrt(self.sq / self.n) * scale, digits), "max": round(self.peak * scale, digits),
                "samples": self.n}


@dataclass
class TurnAttempt:
    start: float  # s
    from_aisle: int
    headland: str  # 'start' or 'far'
    x: float
    y: float
    end: float | None = None
    end_at: tuple[float, float] | None = None  # where it entered the next aisle
    to_aisle: int | None = None
    completed: bool = False
    outcome: str = "unfinished"

    def to_json(self) -> dict[str, Any]:
        return {"t": round(self.start, 2), "from_aisle": self.from_aisle, "headland": self.headland,
                "completed": self.completed, "outcome": self.outcome,
                "to_aisle": self.to_aisle, "t_end": None if self.end is None else round(self.end, 2)}


@dataclass
class Metrics:
    field: Field
    interior: float = INTERIOR
    distance: float = 0.0
    ticks: int = 0
    region: str = ""
    aisles_completed: list[dict[str, Any]] = _field(default_factory=list)
    turns: list[TurnAttempt] = _field(default_factory=list)
    cross: _Stats = _field(default_factory=_Stats)
    cross_in: _Stats = _field(default_factory=_Stats)
    head: _Stats = _field(default_factory=_Stats)
    head_in: _Stats = _field(default_factory=_Stats)
    min_clearance: float = math.inf
    min_clearance_where: tuple[float, float] | None = None
    min_clearance_aisle: float = math.inf
    left_field: tuple[float, float, float] | None = None  # t, x, y
    module_ticks: dict[str, int] = _field(default_factory=dict)
    module_changes: list[tuple[float, str]] = _field(default_factory=list)
    go_home_states: list[tuple[float, str]] = _field(default_factory=list)
    go_home_start: tuple[float, float, float] | None = None  # t, x, y when GoHome first ran
    go_home_min_dist: float = math.inf
    go_home_min_at: float | None = None
    trail: list[tuple[float, float, float]] = _field(default_factory=list)  # x, y, heading per tick
    trail_modules: list[str] = _field(default_factory=list)
    last_aisle: int | None = None  # the aisle the robot was last in
    # Calls for help (/mission/help): {t, reason, x, y, resolved_s}, x and y the true pose at the call.
    interventions: list[dict[str, Any]] = _field(default_factory=list)

    def __post_init__(self) -> None:
        f = self.field
        self.episodes = GoHomeEpisodes(f.home)
        self._length = f.bed_length
        self._bounds = f.bounds
        # Curved beds or ragged ends: regions and errors in field coordinates (Field.region, Field.to_field).
        self._plain = f.bend.straight and not f.bed_ends
        self._interior_span = tuple(
            (a.x0 if a.both0 is None else a.both0, a.x1 if a.both1 is None else a.both1) for a in f.aisles)
        # Field.aisle_at's terms, worked out once; the region names, made once.
        self._pitch = f.pitch
        self._half_aisle = f.aisle_width / 2
        self._aisle_count = f.bed_count - 1
        self._aisle_names = tuple(f"aisle {k}" for k in range(self._aisle_count))
        self._aisle_y = tuple(a.y for a in f.aisles)
        self._visit: tuple[int, str, float] | None = None  # aisle, end entered by, time
        self._help: dict[str, Any] | None = None  # the open intervention
        self._last: tuple[float, float] | None = None
        self._module: str | None = None
        self._go_home_state: str | None = None
        x, y, _ = f.start
        self.region, _ = self._where(x, y)
        self._enter(self.region, x, y, 0.0)

    # -- per tick --------------------------------------------------------------
    def update(self, world: Any, module: str | None, go_home_state: str | None,
               flags: frozenset[str] | None = None, help_call: Any = None) -> None:
        """Account for the tick just simulated (the world's pose is the one after it).

        ``world``: a :class:`World` or any world of its interface (rowpilot.sim.worlds), hence Any.

        ``flags``: the flags the tree read this tick (default: the world's schedule).
        ``help_call``: the tree's ``/mission/help`` after the tick (None: no call).
        """
        t = world.time
        st = world.tank.state
        x, y, heading = st.x, st.y, st.heading
        self.ticks += 1
        if (help_call is None) != (self._help is None):
            self._help_changed(t, x, y, help_call)
        last = self._last
        step = 0.0 if last is None else math.hypot(x - last[0], y - last[1])
        self.distance += step
        self._last = (x, y)
        self.trail.append((x, y, heading))
        name = module or ""
        self.trail_modules.append(name)
        if module != self._module:
            self.module_changes.append((t, name))
            self._module = module
        ticks = self.module_ticks
        ticks[name] = ticks.get(name, 0) + 1
        if module == "GoHome":
            if self.go_home_start is None:
                self.go_home_start = (t, x, y)
            d = math.hypot(x - self.field.home[0], y - self.field.home[1])
            if d < self.go_home_min_dist:
                self.go_home_min_dist = d
                self.go_home_min_at = t
        if go_home_state != self._go_home_state:
            if self._go_home_state is not None:
                self.go_home_states.append((t, go_home_state or ""))
            self._go_home_state = go_home_state

        region, aisle = self._where(x, y)
        if region != self.region:
            self._leave(self.region, region, x, y, t, module)
            self._enter(region, x, y, t)
            self.region = region
        if aisle is not None:
            self.last_aisle = aisle
        # The exact clearance only when it could be a new minimum: in an aisle, of the aisles' (never
        # under the run's), elsewhere of the run's.
        in_aisle = self._visit is not None and aisle is not None
        floor = self.min_clearance_aisle if in_aisle else self.min_clearance
        clearance = math.inf
        if world.clearance_may_be_below(floor):
            clearance = world.clearance
            if clearance < self.min_clearance:
                self.min_clearance = clearance
                self.min_clearance_where = (x, y)
        self.episodes.update(t, x, y, heading, module, world.flags() if flags is None else flags, aisle,
                             self.last_aisle)
        if in_aisle and self._visit is not None:  # (in_aisle holds only with a visit)
            k, entered, _ = self._visit
            if clearance < self.min_clearance_aisle:
                self.min_clearance_aisle = clearance
            if step == 0.0:
                return  # a robot at rest (Idle, or pinned against a plant) is not tracking the row
            want = 0.0 if entered == "start" else math.pi
            if self._plain:
                e = y - self._aisle_y[k]
                he = math.remainder(heading - want, math.tau)
                inside = self.interior <= x <= self._length - self.interior
            else:
                s, n = self.field.to_field(x, y)
                e = n - self._aisle_y[k]
                he = math.remainder(heading - self.field.direction(s) - want, math.tau)
                lo, hi = self._interior_span[k]
                inside = lo + self.interior <= s <= hi - self.interior
            self.cross.add(e)
            self.head.add(he)
            if inside:
                self.cross_in.add(e)
                self.head_in.add(he)

    def _help_changed(self, t: float, x: float, y: float, call: Any) -> None:
        """A call for help was raised (call) or cleared (None) this tick."""
        if call is not None:
            reason = getattr(call, "reason", None)
            self._help = {"t": round(t, 2), "reason": str(call) if reason is None else str(reason),
                          "x": round(x, 3), "y": round(y, 3), "resolved_s": None}
            self.interventions.append(self._help)
        elif self._help is not None:
            self._help["resolved_s"] = round(t - float(self._help["t"]), 2)
            self._help = None

    def _where(self, x: float, y: float) -> tuple[str, int | None]:
        """The region (x, y) lies in ("out", "headland start", "headland far", "aisle K" or "beds") and K or None."""
        if not self._plain:
            return self.field.region(x, y)
        xmin, ymin, xmax, ymax = self._bounds
        if not (xmin <= x <= xmax and ymin <= y <= ymax):
            return "out", None
        if x < 0.0:
            return "headland start", None
        if x > self._length:
            return "headland far", None
        # Field.aisle_at (0 <= x <= length holds here)
        k = round(-y / self._pitch)
        if 0 <= k < self._aisle_count and abs(y + k * self._pitch) <= self._half_aisle:
            return self._aisle_names[k], k
        return "beds", None

    def _enter(self, region: str, x: float, y: float, t: float) -> None:
        if region.startswith("aisle"):
            k = int(region.split()[1])
            along = x if self._plain else self.field.to_field(x, y)[0]
            entered = "start" if along < self._length / 2 else "far"
            self._visit = (k, entered, t)
            open_turn = self.turns[-1] if self.turns and self.turns[-1].end is None else None
            if open_turn is not None:
                open_turn.end, open_turn.end_at, open_turn.to_aisle = t, (x, y), k
                if entered != open_turn.headland:
                    open_turn.outcome = f"entered aisle {k} from the other end"
                elif abs(k - open_turn.from_aisle) == 1:
                    open_turn.completed, open_turn.outcome = True, f"into aisle {k}"
                elif k == open_turn.from_aisle:
                    open_turn.outcome = f"back into aisle {k}"
                else:
                    open_turn.outcome = f"into aisle {k}, skipping {abs(k - open_turn.from_aisle) - 1}"
        elif region == "out" and self.left_field is None:
            self.left_field = (t, x, y)

    def _leave(self, region: str, new: str, x: float, y: float, t: float, module: str | None = None) -> None:
        if not region.startswith("aisle") or self._visit is None:
            return
        k, entered, t_in = self._visit
        self._visit = None
        if new.startswith("headland"):
            end = new.split()[1]
            if end != entered:
                self.aisles_completed.append({"aisle": k, "direction": "+x" if entered == "start" else "-x",
                                              "t_in": round(t_in, 2), "t_out": round(t, 2)})
            if module != "GoHome":  # leaving to go home is not a headland turn
                self.turns.append(TurnAttempt(t, k, end, x, y))

    # -- the result ------------------------------------------------------------
    def result(self, time: float, collisions: list, rows_picked: Any, wall: float | None,
               final_pose: tuple[float, float, float]) -> dict[str, Any]:
        f = self.field
        home = f.home
        self.episodes.finish(time)
        go_home: dict[str, Any] | None = None
        if self.go_home_start is not None:
            t, x, y = self.go_home_start
            go_home = {
                "first_ran": round(t, 2),
                "at": [round(x, 3), round(y, 3)],
                "distance_to_home_then": round(math.hypot(x - home[0], y - home[1]), 3),
                "min_distance_to_home": round(self.go_home_min_dist, 3),
                "min_distance_at": None if self.go_home_min_at is None else round(self.go_home_min_at, 2),
                "final_distance_to_home": round(math.hypot(final_pose[0] - home[0], final_pose[1] - home[1]), 3),
                "states": [[round(t, 2), s] for t, s in self.go_home_states],
            }
        turns_done = sum(1 for a in self.turns if a.completed)
        return {
            "field": f.name,
            "sim_time": round(time, 3),
            "wall_time": None if wall is None else round(wall, 3),
            "real_time_factor": None if not wall else round(time / wall, 1),
            "ticks": self.ticks,
            "aisles": f.bed_count - 1,
            "aisles_completed": len(self.aisles_completed),
            "aisles_covered": len({a["aisle"] for a in self.aisles_completed}),  # distinct aisles among them
            "aisle_runs": self.aisles_completed,
            "headland_turns_attempted": len(self.turns),
            "headland_turns_completed": turns_done,
            "headland_turns": [a.to_json() for a in self.turns],
            "collisions": len(collisions),
            "collision_list": [c.to_json() for c in collisions],
            "min_clearance_cm": None if math.isinf(self.min_clearance) else round(self.min_clearance * 100, 1),
            "min_clearance_at": None if self.min_clearance_where is None else [round(v, 3) for v in self.min_clearance_where],
            "min_clearance_in_aisles_cm": None if math.isinf(self.min_clearance_aisle) else round(self.min_clearance_aisle * 100, 1),
            "cross_track_cm": self.cross.summary(100.0),
            "cross_track_interior_cm": self.cross_in.summary(100.0),
            "heading_error_deg": self.head.summary(180.0 / math.pi),
            "heading_error_interior_deg": self.head_in.summary(180.0 / math.pi),
            "distance_m": round(self.distance, 2),
            "interventions": [dict(i) for i in self.interventions],
            "m_per_intervention": round(self.distance / len(self.interventions), 1) if self.interventions else None,
            "rows_picked": rows_picked,
            "left_field": None if self.left_field is None else {
                "t": round(self.left_field[0], 2), "x": round(self.left_field[1], 2), "y": round(self.left_field[2], 2)},
            "final_pose": {"x": round(final_pose[0], 3), "y": round(final_pose[1], 3),
                           "heading_deg": round(math.degrees(final_pose[2]), 1), "region": self.region},
            "module_seconds": {m: round(n / max(self.ticks, 1) * time, 2) for m, n in sorted(self.module_ticks.items())},
            "go_home": go_home,
            "go_home_episodes": self.episodes.to_json(),
        }


def summary_text(r: dict[str, Any]) -> str:
    """The end-of-run summary, for people."""
    lines = []
    runs = ", ".join(f"{a['aisle']} {a['direction']} ({a['t_in']:.0f}-{a['t_out']:.0f} s)" for a in r["aisle_runs"])
    lines.append(f"  aisles completed       {r['aisles_completed']} of {r['aisles']}" + (f": {runs}" if runs else ""))
    turns = "; ".join(f"{a['t']:.0f} s from aisle {a['from_aisle']}: {a['outcome']}" for a in r["headland_turns"])
    lines.append(f"  headland turns         {r['headland_turns_completed']} completed of {r['headland_turns_attempted']} attempted"
                 + (f" ({turns})" if turns else ""))
    if r["collisions"]:
        first = r["collision_list"][0]
        more = f" (+{r['collisions'] - 1} more)" if r["collisions"] > 1 else ""
        lines.append(f"  collisions             {r['collisions']}: first at {first['t']:.1f} s, "
                     f"({first['x']:.2f}, {first['y']:.2f}), {first['what']}{more}")
    else:
        lines.append("  collisions             0")
    lines.append(f"  min clearance          {_cm(r['min_clearance_cm'])} (in aisles {_cm(r['min_clearance_in_aisles_cm'])})")
    c, ci = r["cross_track_cm"], r["cross_track_interior_cm"]
    lines.append(f"  cross-track in aisles  RMS {_cm(c['rms'])}, max {_cm(c['max'])}; "
                 f"interior RMS {_cm(ci['rms'])}, max {_cm(ci['max'])}")
    h, hi = r["heading_error_deg"], r["heading_error_interior_deg"]
    lines.append(f"  heading error          RMS {_deg(h['rms'])}, max {_deg(h['max'])}; "
                 f"interior RMS {_deg(hi['rms'])}, max {_deg(hi['max'])}")
    lines.append(f"  distance               {r['distance_m']:.1f} m; rows picked (the tree's count) {r['rows_picked']}")
    calls = r.get("interventions") or []
    if calls:
        each = "; ".join(f"{c['t']:.0f} s {c['reason']} at ({c['x']:.2f}, {c['y']:.2f}), "
                         + ("unresolved" if c["resolved_s"] is None else f"resolved after {c['resolved_s']:.0f} s")
                         for c in calls)
        lines.append(f"  calls for help         {len(calls)} ({r['m_per_intervention']:.0f} m per intervention): {each}")
    else:
        lines.append("  calls for help         0")
    mods = ", ".join(f"{m} {s:.0f} s" for m, s in r["module_seconds"].items())
    lines.append(f"  modules                {mods}")
    g = r["go_home"]
    if g:
        states = ", ".join(f"{s} at {t:.0f} s" for t, s in g["states"]) or "no state change"
        lines.append(f"  GoHome                 from {g['first_ran']:.0f} s at ({g['at'][0]:.2f}, {g['at'][1]:.2f}), "
                     f"{g['distance_to_home_then']:.1f} m from home; {states}; closest to home "
                     f"{g['min_distance_to_home']:.1f} m at {g['min_distance_at']:.0f} s, final {g['final_distance_to_home']:.1f} m")
    for i, e in enumerate(r.get("go_home_episodes") or []):
        if e["arrived_s"] is None:
            home = "never stopped at home"
        else:
            if e["stop_error_m"] > NEAR_HOME_M:  # at rest, but not at home: say so rather than a stop error
                home = f"never reached home: stood still {e['stop_error_m']:.1f} m from it from {e['arrived_s']:.0f} s"
            else:
                home = f"stopped {e['stop_error_m'] * 100:.0f} cm from home at {e['arrived_s']:.0f} s"
            home += f", left at {e['left_s']:.0f} s" if e["left_s"] is not None else ", still there"
        if e["resumed_s"] is None and e.get("ended_s") is not None:
            back = (f"not resumed: it never got {TRIP_M:g} m from where GoHome took over (at most "
                    f"{e['farthest_m']:.2f} m); {e['ended_by']} ran again at {e['ended_s']:.0f} s")
        elif e["resumed_s"] is None:
            back = "not resumed"
        else:
            where = f"aisle {e['resumed_aisle']}" if e["resumed_aisle"] is not None else "outside an aisle"
            back = (f"resumed at {e['resumed_s']:.0f} s in {where} (left from aisle {e['from_aisle']}, "
                    f"{e['resume_offset_m']:.2f} m from where it left)")
        lines.append(f"  go-home episode {i + 1}      {e['flag']} at {e['start_s']:.0f} s: {home}; {back}")
    if r["left_field"]:
        lf = r["left_field"]
        lines.append(f"  left the field         at {lf['t']:.1f} s, ({lf['x']:.2f}, {lf['y']:.2f})")
    fp = r["final_pose"]
    lines.append(f"  final pose             ({fp['x']:.2f}, {fp['y']:.2f}) heading {fp['heading_deg']:.0f} deg, {fp['region']}")
    wall = r["wall_time"]
    lines.append(f"  sim time {r['sim_time']:.1f} s, wall time " + (f"{wall:.1f} s ({r['real_time_factor']}x real time)" if wall else "-"))
    return "\n".join(lines)


def _cm(v: Any) -> str:
    return "-" if v is None else f"{v:.1f} cm"


def _deg(v: Any) -> str:
    return "-" if v is None else f"{v:.1f} deg"
