"""The MuJoCo world: the same field and tree in a physics engine nobody on the team wrote.

``rowpilot sim --world mujoco`` (and ``sim serve``, and ``world: mujoco`` in
a sweep spec) runs :class:`~rowpilot.sim.mujoco.world.MujocoWorld` in place
of :class:`rowpilot.sim.world.World`: the field file built as a 3D scene
(:mod:`~rowpilot.sim.mujoco.scene`), the tank as a body on sprung wheels with
velocity servos and contact friction, the LIDAR as rays. It needs the
``mujoco`` extra (``pip install -e '.[mujoco]'``, which installs
``mujoco-core``, MuJoCo's headless bindings); importing this package
without it raises ImportError, which :func:`rowpilot.sim.worlds.make_world`
turns into one line saying how to install it.
"""

from rowpilot.sim.mujoco.world import MujocoWorld

__all__ = ["MujocoWorld"]
