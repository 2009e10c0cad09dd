"""``rowpilot sim --operator SECONDS``: a person who answers each call for help after that many simulated seconds.

When a call for help (``/mission/help``) has stood for ``delay`` seconds,
the operator walks up and does what a farm hand would:

- takes away the obstacle nearest the robot's path (the obstacle whose
  nearest point is closest to the stretch from the robot's reference point
  to 1 m ahead of it), if one lies within :data:`REACH` of that stretch;
  and for a call that says the robot is off the field (:data:`OFF_FIELD`)
  lifts it back as well (below): a crate taken away there left it where it
  was, still beyond, and it called again (real fields 56, 104, 168);
- otherwise, for a call that says the robot was stopped in its path
  (:data:`STOPPED`) in an aisle, facing along it, pushes back into their beds the clumps of overhanging
  canopy that come within :data:`TUCK` of the robot's sides along that
  stretch, if there are any (what a grower does for a robot held by
  leaves: putting it down where it stands changes nothing, seed 130);
- otherwise (nothing blocks it: the robot is lost, or stuck on a plant)
  lifts the robot back onto the centre line of its aisle (the aisle it is
  in, else the aisle nearest where it stands: a farm hand carries the
  robot to the closest aisle, not to the one it last drove, which may be
  many aisles of headland away), facing along the aisle the way it faced,
  at rest; for a call that says aisles were never picked
  (:data:`UNPICKED`), the nearest aisle no run has completed yet, at its
  end nearest the robot, facing into it;

then presses "resolved" (as on the web page), so the tree carries on. Each
answer is one entry of :attr:`SimOperator.actions` (``operator`` in the
metrics). Everything is in simulated time: a run with an operator is as
deterministic as one without.
"""

from __future__ import annotations

import math
from typing import Any

from rowpilot.core import keys

__all__ = ["SimOperator", "REACH", "AHEAD", "OFF_FIELD", "UNPICKED", "STOPPED", "TUCK"]

#: m ahead of the reference point that count as the robot's path.
AHEAD = 1.0
#: An obstacle farther than this (m) from the path is not what blocks the robot.
REACH = 1.0
#: When placing the robot back: m kept from where its aisle's plants begin and end.
END_KEEP = 0.6
#: Words of a call that says aisles were left (trees/field_picking.yaml's END): the operator carries
#: the robot to one of them.
UNPICKED = "never picked"
#: Words of a call that says the robot is off the field (trees/field_watch.yaml's): the operator carries it
#: back to an aisle, and takes away what stood in its way.
OFF_FIELD = "beyond the field's known edge"
#: Words of a call that says the robot was stopped in its path (trees/field_recover.yaml's call).
STOPPED = "stopped by an obstacle"
#: m beside the robot's sides within which overhanging canopy along the path ahead is tucked back.
TUCK = 0.05


def _point_segment(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    ex, ey = bx - ax, by - ay
    den = ex * ex + ey * ey
    u = ((px - ax) * ex + (py - ay) * ey) / den if den > 0 else 0.0
    u = min(max(u, 0.0), 1.0)
    return math.hypot(ax + u * ex - px, ay + u * ey - py)


def _segments_distance(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> float:
    """Distance between two segments (0 when they cross)."""
    ax, ay, bx, by = a
    cx, cy, dx, dy = b

    def side(px: float, py: float, qx: float, qy: float, rx: float, ry: float) -> float:
        return (qx - px) * (ry - py) - (qy - py) * (rx - px)

    d1, d2 = side(ax, ay, bx, by, cx, cy), side(ax, ay, bx, by, dx, dy)
    d3, d4 = side(cx, cy, dx, dy, ax, ay), side(cx, cy, dx, dy, bx, by)
    if d1 * d2 < 0 and d3 * d4 < 0:
        return 0.0
    return min(_point_segment(ax, ay, cx, cy, dx, dy), _point_segment(bx, by, cx, cy, dx, dy),
               _point_segment(cx, cy, ax, ay, bx, by), _point_segment(dx, dy, ax, ay, bx, by))


class SimOperator:
    """Answers calls for help in a :class:`~rowpilot.app.sessions.sim.Simulation` (see the module docstring)."""

    def __init__(self, sim: Any, delay: float) -> None:
        if delay < 0:
            raise ValueError("the operator's delay must be >= 0")
        self.sim = sim
        self.delay = delay
        self.actions: list[dict[str, Any]] = []
        self._call: Any = None
        self._seen = 0.0  # when the call standing was first seen
        self._answered = False

    def after_step(self) -> None:
        """Once a tick, after the world moved: answer the call standing if it has waited long enough."""
        sim = self.sim
        call = sim.runner.get(keys.HELP)
        t = sim.world.time
        if call is None:
            self._call = None
            return
        if call is not self._call:
            self._call, self._seen, self._answered = call, t, False
        if self._answered or t - self._seen < self.delay - 1e-9:
            return
        self._answered = True
        self.actions.append(self.answer(call))
        sim.runner.resolve_help()

    def answer(self, call: Any) -> dict[str, Any]:
        """Take the obstacle nearest the path away, else put the robot back in its aisle; what was done."""
        world = self.sim.world
        field = world.field
        x, y, h = world.pose
        path = (x, y, x + AHEAD * math.cos(h), y + AHEAD * math.sin(h))
        best, nearest = math.inf, None
        for i in world.obstacles_present():
            o = field.obstacles[i]
            if o.circle is not None:
                cx, cy, r = field.circles[o.circle].tolist()
                d = _point_segment(cx, cy, *path) - r
            else:
                d = min(_segments_distance(path, tuple(field.segments[j].tolist())) for j in o.segments)
            if d < best:
                best, nearest = d, o
        base = {"t": round(world.time, 2), "call": str(getattr(call, "reason", call))}
        if nearest is not None and best <= REACH:
            world.remove_obstacle(nearest.index)
            removed = {"action": "removed", "what": nearest.name, "distance_m": round(max(best, 0.0), 3)}
            if OFF_FIELD not in base["call"]:
                return {**base, **removed}
            base["removed"] = nearest.name
        tucked = self._tuck_canopy(path) if STOPPED in base["call"] and self._along_aisle(x, y, h) else []
        if tucked:
            return {**base, "action": "tucked", "what": ", ".join(tucked)}
        left = self._unpicked() if UNPICKED in base["call"] else []
        k = self._aisle(x, y, among=left)
        a = field.aisles[k]
        s, _ = field.to_field(x, y)
        lo = (a.x0 if a.both0 is None else a.both0) + END_KEEP
        hi = (a.x1 if a.both1 is None else a.both1) - END_KEEP
        s = min(max(s, lo), hi) if lo <= hi else (a.x0 + a.x1) / 2
        px, py = field.from_field(s, a.y)
        along = field.direction(s)
        if left:  # an aisle never picked: at its end nearest the robot, facing into it, as an operator would
            backwards = s > 0.5 * (a.x0 + a.x1)
        else:
            backwards = math.cos(h - along) < 0
        heading = math.remainder(along + (math.pi if backwards else 0.0), math.tau)
        world.place(px, py, heading)
        return {**base, "action": "placed", "what": f"aisle {k}", "x": round(px, 3), "y": round(py, 3)}

    def _along_aisle(self, x: float, y: float, h: float) -> bool:
        """Whether (x, y) lies in an aisle and heading ``h`` runs along it."""
        field = self.sim.world.field
        return field.aisle_at(x, y) is not None and abs(math.cos(h - field.direction(field.to_field(x, y)[0]))) > 0.9

    def _tuck_canopy(self, path: tuple[float, float, float, float]) -> list[str]:
        """Push back into its bed the overhanging canopy that comes within TUCK of the robot's sides along
        the path ahead (what a grower does for a robot held by leaves in its aisle); what was tucked."""
        world = self.sim.world
        field = world.field
        side = field.robot.width / 2 + TUCK
        hits = [i for i in world.circles_present() if field.circle_kinds[i].startswith("plant overhang")
                and _point_segment(*field.circles[i, :2].tolist(), *path) - float(field.circles[i, 2]) < side]
        world.remove_circles(hits)
        return [field.circle_kinds[i] for i in hits]

    def _unpicked(self) -> list[int]:
        """The field's aisles no run along them completed yet (the metrics')."""
        done = {int(a["aisle"]) for a in self.sim.metrics.aisles_completed}
        return [a.index for a in self.sim.world.field.aisles if a.index not in done]

    def _aisle(self, x: float, y: float, among: list[int] | None = None) -> int:
        """The aisle (x, y) is in, else the aisle whose centre line (between its ends) is nearest (x, y);
        with ``among``, the nearest of those aisles."""
        field = self.sim.world.field
        k = field.aisle_at(x, y)
        if k is not None and (not among or k in among):
            return int(k)
        s, n = field.to_field(x, y)
        if not field.aisles:
            return min(max(round(-n / field.pitch), 0), field.bed_count - 2)
        pool = [a for a in field.aisles if a.index in among] if among else field.aisles
        return min(pool, key=lambda a: math.hypot(max(a.x0 - s, 0.0, s - a.x1), n - a.y)).index
