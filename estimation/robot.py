"""The mission's model of the robot: its footprint, its treads, its motor controller, its LIDAR.

Every leaf that needs a dimension, a speed or the motor mapping reads it from
one :class:`RobotModel`, declared once: the ``robot:`` section of the
mission's tree file (or a robot file it names, ``robot: tank.yaml``), with
the original strawberry tank's values as the defaults below. The tree
loader builds it (``trees/robot_file.py``) and hands it to each leaf that
takes a ``robot`` argument.

This is what the *mission assumes*. The simulator's field files carry a
``robot:`` of their own (``sim/field.py``'s ``RobotSpec``: the simulated
tank's true dynamics, slip, skid and acceleration included): that is the
*world's truth*. The mission never reads its dynamics; its geometry (the
footprint, the track width, the LIDAR's mounting pose), which an installer
measures and writes in the robot file, the simulator gives the mission's
model before the tree's own ``robot:`` (``app/sessions/field_robot.py``).
The two share names where they mean the same quantity, so a model can be
checked against a world.

The motor mapping (the original's goals -> servo commands, and its inverse,
servo commands -> tread speeds) lives here too, so the formula is written once.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

from rowpilot.core.values import Goals

__all__ = ["Command", "GoalMapping", "LidarModel", "RobotModel", "DEFAULT_ROBOT", "servo_commands",
           "tread_speeds", "describe_fields"]


def _doc(text: str, unit: str = "") -> dict[str, str]:
    return {"doc": text, "unit": unit}


@dataclass(frozen=True)
class Command:
    """The motor controller: the servo command each tread is sent, and what it does with it."""

    neutral: int = field(default=95, metadata=_doc("the command of zero tread speed (the original's 95)", "servo units"))
    span: int = field(default=70, metadata=_doc("command units per unit of tread percent", "servo units"))
    deadband: tuple[int, int] | None = field(default=(90, 95), metadata=_doc(
        "commands that leave a tread at rest, [low, high] (null: none)", "servo units"))
    stop: int = field(default=90, metadata=_doc("the controller's real stop (the original's Idle leaves 95)",
                                                "servo units"))


@dataclass(frozen=True)
class GoalMapping:
    """How the goals become tread percents, as the original mapped them (``MotorsOut``)."""

    speed_multiplier: float = field(default=0.35, metadata=_doc(
        "tread percent at a forward goal of 1 (the original's SPEED_MULTI)", "fraction of full speed"))
    turn_gain: float = field(default=0.5, metadata=_doc(
        "tread percent added to one tread and taken from the other at a turning goal of 1", "fraction of full speed"))


@dataclass(frozen=True)
class LidarModel:
    """The LIDAR as the mission reads it: its range and where it is mounted on the robot.

    The table is indexed by the sensor's own angle (0 = where its zero
    points, counter-clockwise); the mounting pose carries a return into the
    robot frame: ``offset + R(yaw) (r cos a, r sin a)``. The order the sensor
    samples its angles in (its spin, its first angle) needs no model: each
    angle's stamp says when it was measured (``core/freshness.py``).
    """

    range: float = field(default=3.0, metadata=_doc("farthest return; the table stores this for no return", "m"))
    min_range: float = field(default=0.10, metadata=_doc("nearer returns are not points (the blind zone)", "m"))
    offset: tuple[float, float] = field(default=(0.0, 0.0), metadata=_doc(
        "where the sensor's centre is: [ahead of, left of] the reference point (the footprint's centre)", "m"))
    yaw: float = field(default=0.0, metadata=_doc(
        "the mounting rotation: where the sensor's angle 0 points, counter-clockwise from the robot's heading "
        "(-180..180)", "deg"))

    @property
    def mounted(self) -> bool:
        """The sensor is not at the reference point facing ahead: its returns need the mounting pose."""
        return self.offset != (0.0, 0.0) or self.yaw != 0.0

    @property
    def max_range_mm(self) -> int:
        """The table's no-return value, in the table's unit."""
        return int(round(self.range * 1000.0))

    @property
    def min_range_mm(self) -> int:
        return int(round(self.min_range * 1000.0))


@dataclass(frozen=True)
class RobotModel:
    """The robot the mission drives, as one value (module docstring). Lengths in m, speeds in m/s.

    The reference point is the footprint's centre, midway between the
    treads; x ahead, y to the left. Derived figures (``speed_per_forward``,
    ``rate_per_turning``) follow from the fields, so a change of tread speed
    or track width changes every leaf's motion model at once.
    """

    length: float = field(default=0.60, metadata=_doc("footprint along the heading, centred on the reference point", "m"))
    width: float = field(default=0.50, metadata=_doc("footprint across", "m"))
    track_width: float = field(default=0.40, metadata=_doc("between the tread centre lines", "m"))
    tread_speed: float = field(default=0.5, metadata=_doc(
        "a tread's speed at tread percent 1 (the original's MAX_FORWARD_SPEED)", "m/s"))
    command: Command = field(default_factory=Command, metadata=_doc("the motor controller"))
    goals: GoalMapping = field(default_factory=GoalMapping, metadata=_doc("how goals become tread percents"))
    lidar: LidarModel = field(default_factory=LidarModel, metadata=_doc("the LIDAR as the mission reads it"))

    def problems(self) -> list[tuple[str, str]]:
        """What is wrong with this model: (dotted field, message) pairs; empty when it is sound."""
        out = []
        for name in ("length", "width", "track_width", "tread_speed"):
            if not getattr(self, name) > 0:
                out.append((name, f"must be > 0, not {getattr(self, name)}"))
        if self.track_width > self.width:
            out.append(("track_width", f"{self.track_width} is wider than the footprint's width {self.width}"))
        if self.command.span <= 0:
            out.append(("command.span", f"must be > 0, not {self.command.span}"))
        db = self.command.deadband
        if db is not None and db[1] < db[0]:
            out.append(("command.deadband", "is [low, high] with low <= high"))
        if not 0 < self.goals.speed_multiplier <= 1:
            out.append(("goals.speed_multiplier", f"must be in (0, 1], not {self.goals.speed_multiplier}"))
        if not 0 < self.goals.turn_gain <= 1:
            out.append(("goals.turn_gain", f"must be in (0, 1], not {self.goals.turn_gain}"))
        if not 0 <= self.lidar.min_range < self.lidar.range:
            out.append(("lidar.min_range", f"must be in 0 .. range ({self.lidar.range}), not {self.lidar.min_range}"))
        if not -180.0 <= self.lidar.yaw <= 180.0:
            out.append(("lidar.yaw", f"must be in -180 .. 180 degrees, not {self.lidar.yaw:g}"))
        if not all(abs(v) <= max(self.length, self.width) for v in self.lidar.offset):
            out.append(("lidar.offset", f"{list(self.lidar.offset)} puts the sensor off the robot "
                                        f"(the footprint is {self.length} x {self.width} m)"))
        return out

    # -- what follows from the fields ---------------------------------------------
    @property
    def half_width(self) -> float:
        return self.width / 2

    @property
    def front(self) -> float:
        """m from the reference point to the footprint's front (and back) edge."""
        return self.length / 2

    @property
    def speed_per_forward(self) -> float:
        """m/s a forward goal of 1 drives at (0.35 x 0.5 = 0.175 for the tank)."""
        return self.goals.speed_multiplier * self.tread_speed

    @property
    def rate_per_turning(self) -> float:
        """rad/s a turning goal of 1 turns at, left positive (2 x 0.5 x 0.5 / 0.40 = 1.25 for the tank)."""
        return 2 * self.goals.turn_gain * self.tread_speed / self.track_width

    def motion(self, goals: Goals) -> tuple[float, float]:
        """(m/s ahead, rad/s left) the goals ask for, as the mapping and the treads would give them."""
        return goals.forward * self.speed_per_forward, goals.turning * self.rate_per_turning

    def turning_for(self, rate: float, limit: float = 1.0) -> float:
        """The turning goal that asks ``rate`` rad/s, clipped to ±``limit``."""
        return max(-limit, min(limit, rate / self.rate_per_turning))

    def servo(self, goals: Goals) -> tuple[float, float]:
        """The untruncated servo commands (left, right) for the goals: :func:`servo_commands`."""
        return servo_commands(goals, self.command.neutral, self.command.span, self.goals.speed_multiplier,
                              self.goals.turn_gain)

    def tread_speeds(self, cmd: Any) -> tuple[float, float]:
        """(left, right) tread speeds, m/s, for two servo commands: :func:`tread_speeds`."""
        return tread_speeds(cmd, self.command.neutral, self.command.span, self.command.deadband, self.tread_speed)


#: The original strawberry tank.
DEFAULT_ROBOT = RobotModel()


def servo_commands(goals: Goals, center: float, span: float, speed_multiplier: float,
                   turn_gain: float) -> tuple[float, float]:
    """The original's mapping: ``center - span * (forward*multiplier -/+ gain*turning)``, untruncated."""
    ahead = goals.forward * speed_multiplier
    turn = turn_gain * goals.turning
    return center - span * (ahead - turn), center - span * (ahead + turn)


def tread_speeds(cmd: Any, neutral: float, span: float, deadband: tuple[float, float] | None,
                 tread_speed: float) -> tuple[float, float]:
    """(left, right) tread speeds in m/s for two servo commands: the mapping inverted, the deadband at rest."""
    out = []
    for c in cmd:
        if deadband is not None and deadband[0] <= c <= deadband[1]:
            out.append(0.0)
            continue
        p = (neutral - c) / span
        out.append(max(-1.0, min(1.0, p)) * tread_speed)
    return out[0], out[1]


def describe_fields(cls: type = RobotModel, prefix: str = "") -> list[tuple[str, Any, str, str]]:
    """(dotted name, default, meaning, unit) of every field of the model, sections flattened."""
    out: list[tuple[str, Any, str, str]] = []
    default = cls()
    for f in fields(cls):
        value = getattr(default, f.name)
        name = prefix + f.name
        if hasattr(value, "__dataclass_fields__"):
            out += describe_fields(type(value), name + ".")
        else:
            out.append((name, value, f.metadata.get("doc", ""), f.metadata.get("unit", "")))
    return out
