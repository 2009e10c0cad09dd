"""The simulated robot's geometry, told to the mission's robot model as its installer would write it.

A field file's ``robot:`` and ``lidar:`` (``sim/field.py``) are the world's
truth. Most of it the mission must not read: slip, skid, acceleration and
the treads' true speed are what a closed loop copes with. Its geometry is
another matter: the footprint, the track width and where the LIDAR is
mounted (``lidar.offset``, ``lidar.yaw``) are measured with a tape on a real
robot and written in its robot file (``trees/robot_file.py``). A mission that
assumed a LIDAR at the centre facing ahead on a robot whose LIDAR faces
backwards would read the field turned round and drive into it.

So the simulator builds the tree on the field's geometry: :func:`robot_base`
gives the dotted fields of the mission's model (``RobotModel``) that the
field sets other than the original tank's, applied before the tree's own
``robot:`` (which wins where it names a field) and a sweep's ``robot.*``
overrides. For every shipped field it is empty: nothing changes.
"""

from __future__ import annotations

from typing import Any

from rowpilot.core.yamlfile import Where
from rowpilot.estimation.robot import DEFAULT_ROBOT
from rowpilot.sim.field import Field

__all__ = ["robot_base", "describe_base", "check_built_for", "mismatches"]


def _geometry(model: Any) -> dict[str, Any]:
    """The geometry fields of a robot model (the mission's RobotModel) as dotted names."""
    return {"length": model.length, "width": model.width, "track_width": model.track_width,
            "lidar.offset": list(model.lidar.offset), "lidar.yaw": model.lidar.yaw}


def _truth(field: Field) -> dict[str, Any]:
    r, lidar = field.robot, field.lidar
    return {"length": float(r.length), "width": float(r.width), "track_width": float(r.track_width),
            "lidar.offset": [float(lidar.offset[0]), float(lidar.offset[1])], "lidar.yaw": float(lidar.yaw)}


def robot_base(field: Field) -> tuple[dict[str, Any], Where] | None:
    """The field's robot geometry that differs from the original tank's, as dotted model fields (None: none)."""
    tank = _geometry(DEFAULT_ROBOT)
    told = {k: v for k, v in _truth(field).items() if v != tank[k]}
    if not told:
        return None
    return told, Where(str(field.path) if field.path is not None else field.name, 1, 1)


def describe_base(base: dict[str, Any]) -> str:
    """One line for a run's report: what the mission's model took from the field."""
    return ", ".join(f"{k} {v}" for k, v in base.items())


def check_built_for(tree: Any, field: Field) -> None:
    """Raise ValueError if ``tree`` (a LoadedTree) was built on another robot geometry than ``field``'s."""
    base = robot_base(field)
    want = {} if base is None else base[0]
    if tree.robot_base != want:
        built = tree.robot_base or "the original tank's"
        raise ValueError(f"the tree was built on the robot geometry {built}, the field's is "
                         f"{want or 'the original tank'}: build it with robot_base(field)")


def mismatches(model: Any, field: Field) -> list[str]:
    """Where the mission's model (after the tree's own ``robot:``) says other than the field of the robot's
    geometry: ``"lidar.yaw 0.0 (the field's 90.0)"`` each (a tree that assumes another robot than it drives)."""
    truth = _truth(field)
    return [f"{k} {v} (the field's {truth[k]})" for k, v in _geometry(model).items() if v != truth[k]]
