"""Whether a field's obstacle leaves the robot a way past: the world's truth, for judging calls for help.

A benchmark (benchmarks/real_fields.py) asks, for each call for help the
simulated operator answered by taking an obstacle away, whether the robot
had any way to go on without that answer. The mission never sees this:
it knows only its scans. The geometry is the field file's and the robot's
footprint, kept ``margin`` m clear (ObstacleStop's margin):

- ``"no way past"``: in an aisle, the obstacle leaves less than the
  footprint's width between it and both plant lines' canopies (single
  plants reach their radius into the aisle; an aisle narrower than that
  width between its canopies needs only its own); in a headland, less
  between it and the bed ends (the beds beside it, ragged ends included)
  and between it and the headland's edge.
- ``"blocks an aisle's end"``: in a headland, before an aisle's mouth
  (leaving no way straight out of it beside the obstacle), nearer the bed
  ends than the robot needs to turn there (half its width, to drive along
  the lane after, and its half diagonal, swept by the pivot), though there
  may be room to pass it along the lane. Going on means backing out along the aisle and
  turning at its other end, which the mission does not do: a call for
  help is the mission's answer, and this class says so.
- ``"room"``: a way past there was; a call for it is one the mission might
  have spared.

Obstacles that leave by themselves (``to`` in the field file) are ``"leaves"``.
"""

from __future__ import annotations

import math

from rowpilot.sim.field import Field, Obstacle

NO_WAY, AISLE_END, ROOM, LEAVES = "no way past", "blocks an aisle's end", "room", "leaves"


def way_past(field: Field, obstacle: Obstacle, margin: float = 0.04) -> str:
    """One of :data:`NO_WAY`, :data:`AISLE_END`, :data:`ROOM` or :data:`LEAVES` for ``obstacle`` (module docstring)."""
    if math.isfinite(obstacle.t_to):
        return LEAVES
    robot = field.robot
    width = robot.width + 2 * margin
    s, n = field.to_field(obstacle.x, obstacle.y)
    along, across = obstacle.length / 2, obstacle.width / 2  # a box is laid along the beds (or a circle)
    reach = canopy(field)  # the plant lines' canopies reach this far into each aisle
    if 0.0 <= s <= field.bed_length:
        for aisle in field.aisles:
            if abs(n - aisle.y) <= aisle.half_width:
                gaps = (aisle.y + aisle.half_width - reach - (n + across),
                        n - across - (aisle.y - aisle.half_width + reach))
                # (an aisle narrower than the footprint and its margins, canopies in, is driven all the same)
                return ROOM if max(gaps) >= min(width, 2 * (aisle.half_width - reach)) else NO_WAY
        return ROOM  # over a bed: nothing the robot drives through
    far = s > field.bed_length
    pitch = field.pitch
    half_length = robot.length / 2  # the footprint along the lane, either side of its middle

    def bed_end(lo: float, hi: float) -> float | None:
        """The end (on this side) of the beds whose plant strip overlaps n in [lo, hi], the nearest the obstacle."""
        ends = []
        for b in range(field.bed_count):
            top = field.aisle_width / 2 + field.bed_width - b * pitch
            if top - field.bed_width <= hi and lo <= top:
                b0, b1 = field.bed_extent(b)
                ends.append(b1 if far else b0)
        if not ends:
            return None
        return max(ends) if far else min(ends)

    inner_face = s - along if far else s + along
    end = bed_end(n - across - half_length, n + across + half_length)
    inside = math.inf if end is None else abs(inner_face - end)
    outside = (field.bed_length + field.headland - (s + along)) if far else (s - along + field.headland)
    if max(inside, outside) < width:
        return NO_WAY
    # Out of (or into) an aisle whose mouth it covers, the robot must turn between the bed ends and the
    # obstacle: its middle at least half its width out of the bed ends (to drive along the lane after),
    # the pivot sweeping its half diagonal.
    turn = width / 2 + math.hypot(robot.length / 2, robot.width / 2) + margin
    for aisle in field.aisles:
        lo, hi = aisle.y - aisle.half_width, aisle.y + aisle.half_width
        exit_free = max(hi - min(max(n + across, lo), hi), max(min(n - across, hi), lo) - lo)
        if exit_free >= width:
            continue  # a way straight out of the aisle beside it
        mouth = bed_end(lo, hi)
        if mouth is not None and abs(inner_face - mouth) < turn:
            return AISLE_END
    return ROOM


def canopy(field: Field) -> float:
    """m the plant lines' canopies reach into an aisle past the line: the largest single plant's radius
    (``plants.radius``; a line of segments, ``edges``, has none). Canopy reaching farther at places
    (``plants.overhang``) is passed by squeezing or tucked back by the operator: not counted."""
    radii = [float(r) for (_, _, r), kind in zip(field.circles.tolist(), field.circle_kinds) if kind.startswith("plant (")]
    return max(radii, default=0.0)
