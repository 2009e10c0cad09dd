"""A tree file's ``robot:``: the mission's model of the robot (estimation/robot.py), read with ``file:line:col`` errors.

Written in the mission's top tree file, as a mapping or as the name of a
robot file beside it (a YAML mapping of the same fields)::

    robot:                  # every field optional: the original tank's values are the defaults
      length: 0.60          # m, footprint along the heading
      width: 0.50           # m, footprint across
      track_width: 0.40     # m between the tread centre lines
      tread_speed: 0.5      # m/s of a tread at tread percent 1
      command: {neutral: 95, span: 70, deadband: [90, 95], stop: 90}
      goals: {speed_multiplier: 0.35, turn_gain: 0.5}
      lidar: {range: 3.0, min_range: 0.10, offset: [0.0, 0.0], yaw: 0.0}   # offset m ahead, left; yaw deg

    robot: tank.yaml        # or: the same mapping in a file of its own

``rowpilot show TREE --params`` prints the model a tree resolves to.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from rowpilot.core.vocabulary import is_number
from rowpilot.core.yamlfile import FileError, MarkedDict, Where, did_you_mean
from rowpilot.core.yamlfile import load as load_yaml
from rowpilot.estimation.robot import DEFAULT_ROBOT, RobotModel

__all__ = ["read_robot", "apply_overrides", "robot_schema"]


def _sections(cls: type) -> dict[str, dataclasses.Field]:
    return {f.name: f for f in dataclasses.fields(cls)}


def _section_type(f: dataclasses.Field) -> type | None:
    """The dataclass a field holds (a section such as ``command``), else None."""
    default = f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default  # type: ignore[misc]
    return type(default) if dataclasses.is_dataclass(default) else None


def _value(f: dataclasses.Field, value: Any, where: Where, name: str) -> Any:
    """One field's value from the file, checked by the kind of its default: a pair of ints (or null), an int, a number."""
    default = f.default
    if isinstance(default, tuple) and all(isinstance(v, float) for v in default):
        if not (isinstance(value, list) and len(value) == 2 and all(is_number(v) for v in value)):
            raise FileError(where, f"'{name}' is [ahead, left], two numbers, not {value!r}")
        return (float(value[0]), float(value[1]))
    if isinstance(default, tuple):
        if value is None:
            return None
        if not (isinstance(value, list) and len(value) == 2
                and all(isinstance(v, int) and not isinstance(v, bool) for v in value)):
            raise FileError(where, f"'{name}' is [low, high], two whole numbers (or null), not {value!r}")
        return tuple(value)
    if isinstance(default, int) and not isinstance(default, bool):
        if not (isinstance(value, int) and not isinstance(value, bool)):
            raise FileError(where, f"'{name}' must be a whole number (servo commands are integers), not {value!r}")
        return value
    if not is_number(value):
        raise FileError(where, f"'{name}' must be a number, not {value!r}")
    return float(value)


def _read(cls: type, m: Any, where: Where, prefix: str, at: dict[str, Where], base: Any = None) -> Any:
    if not isinstance(m, MarkedDict):
        raise FileError(where, f"'{prefix.rstrip('.') or 'robot'}' must be a mapping of the robot's fields")
    start = cls() if base is None else base  # what the file's fields replace (a field file's robot, in the simulator)
    known = _sections(cls)
    kwargs: dict[str, Any] = {}
    for key in m:
        if key not in known:
            fields = ", ".join(known)
            raise FileError(m.key_at(key), f"unknown field {prefix}{key!r}{did_you_mean(str(key), list(known))}"
                            f"; {'the robot' if not prefix else prefix.rstrip('.')} has {fields}")
        f = known[key]
        name = prefix + key
        at[name] = m.at(key)
        section = _section_type(f)
        if section is not None:
            kwargs[key] = _read(section, m[key], m.at(key), name + ".", at, getattr(start, key))
        else:
            kwargs[key] = _value(f, m[key], m.at(key), name)
    return dataclasses.replace(start, **kwargs)


def read_robot(value: Any, where: Where, tree_path: Path, display: str, base: RobotModel = DEFAULT_ROBOT) -> RobotModel:
    """The model a tree file's ``robot:`` declares (a mapping, or a robot file's name), checked; the fields
    it does not name are ``base``'s (the original tank's, or the simulated robot's geometry)."""
    at: dict[str, Where] = {}
    if isinstance(value, str):
        path = tree_path.parent / value
        if not path.is_file():
            raise FileError(where, f"no such robot file: {value} (a robot file is named relative to the tree file)")
        shown = str(Path(display).parent / value)
        data = load_yaml(path, shown)
        model = _read(RobotModel, data, data.where, "", at, base)
        section = data.where
    else:
        model = _read(RobotModel, value, where, "", at, base)
        section = where
    for name, problem in model.problems():
        raise FileError(at.get(name, section), f"robot.{name} {problem}")
    return model


def apply_overrides(model: RobotModel, settings: dict[str, Any], where: Where) -> RobotModel:
    """The model with dotted fields replaced (``goals.speed_multiplier: 0.3``): a sweep's ``robot.`` overrides."""
    for dotted, value in settings.items():
        parts = dotted.split(".")
        model = _replace(model, parts, value, where, dotted)
    for name, problem in model.problems():
        raise FileError(where, f"robot.{name} {problem}")
    return model


def _replace(obj: Any, parts: list[str], value: Any, where: Where, dotted: str) -> Any:
    known = _sections(type(obj))
    head = parts[0]
    if head not in known:
        raise FileError(where, f"robot.{dotted}: no field {head!r}{did_you_mean(head, list(known))}; "
                        f"fields: {', '.join(known)}")
    f = known[head]
    section = _section_type(f)
    if section is not None:
        if len(parts) == 1:
            raise FileError(where, f"robot.{dotted} is a section: name one of its fields ({', '.join(_sections(section))})")
        return dataclasses.replace(obj, **{head: _replace(getattr(obj, head), parts[1:], value, where, dotted)})
    if len(parts) > 1:
        raise FileError(where, f"robot.{dotted}: {head!r} has no fields")
    return dataclasses.replace(obj, **{head: _value(f, value, where, "robot." + dotted)})


def robot_schema() -> dict[str, Any]:
    """The JSON Schema of ``robot:`` (a robot file's name, or the mapping), with each field's meaning and unit."""

    def section(cls: type, default: Any) -> dict[str, Any]:
        props: dict[str, Any] = {}
        for f in dataclasses.fields(cls):
            value = getattr(default, f.name)
            doc = f.metadata.get("doc", "")
            unit = f.metadata.get("unit", "")
            text = f"{doc} ({unit})" if unit else doc
            if dataclasses.is_dataclass(value):
                props[f.name] = {**section(type(value), value), "description": text}
            elif isinstance(f.default, tuple) and all(isinstance(v, float) for v in f.default):
                props[f.name] = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2,
                                 "default": list(value), "description": text}
            elif isinstance(f.default, tuple):
                props[f.name] = {"anyOf": [{"type": "array", "items": {"type": "integer"}, "minItems": 2, "maxItems": 2},
                                           {"type": "null"}], "default": list(value) if value else None,
                                 "description": text}
            elif isinstance(value, int):
                props[f.name] = {"type": "integer", "default": value, "description": text}
            else:
                props[f.name] = {"type": "number", "default": value, "description": text}
        return {"type": "object", "properties": props, "additionalProperties": False}

    return {"anyOf": [{"type": "string", "description": "a robot file, relative to the tree file"},
                      section(RobotModel, DEFAULT_ROBOT)],
            "description": "the mission's model of the robot (every field optional: the original tank's values)"}
