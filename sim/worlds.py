"""The worlds a tree can drive: ``2d`` (:class:`rowpilot.sim.world.World`) or ``mujoco`` (the optional extra).

``make_world(name, field, seed)`` builds one; every world has the
interface of :class:`~rowpilot.sim.world.World` (``advance``, ``time``,
``pose``, ``flags()``, ``collisions``, ``sample_times``, ``clearance``,
``tank.state``), so the session, the metrics, the views and ``sim serve``
take either.
"""

from __future__ import annotations

from typing import Any

from rowpilot.sim.field import Field

WORLDS = ("2d", "mujoco")
DEFAULT_WORLD = "2d"
INSTALL_MUJOCO = "pip install 'rowpilot[mujoco]' (in a checkout: pip install -e '.[mujoco]')"

__all__ = ["WORLDS", "DEFAULT_WORLD", "WorldUnavailable", "make_world", "require"]


class WorldUnavailable(Exception):
    """A world whose extra is not installed; the message is one line saying how to install it."""


def require(name: str) -> None:
    """Raise :class:`WorldUnavailable` (or ValueError for an unknown name) unless world ``name`` can be built."""
    if name not in WORLDS:
        raise ValueError(f"unknown world {name!r}: the worlds are {', '.join(WORLDS)}")
    if name == "mujoco":
        try:
            import mujoco  # noqa: F401
        except ImportError:
            raise WorldUnavailable(f"--world mujoco needs MuJoCo, which is not installed: {INSTALL_MUJOCO}") from None


def make_world(name: str, field: Field, seed: int = 0) -> Any:
    """A world of kind ``name`` ('2d' or 'mujoco') in ``field``, its sensor noise seeded by ``seed``."""
    require(name)
    if name == "mujoco":
        from rowpilot.sim.mujoco import MujocoWorld

        return MujocoWorld(field, seed)
    from rowpilot.sim.world import World

    return World(field, seed)
