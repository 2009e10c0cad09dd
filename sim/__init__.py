"""The strawberry-field simulator: a tree drives a simulated tank through a field, in lockstep.

- :mod:`rowpilot.sim.field`: field files (beds, aisles, plants, obstacles, the
  robot, its LIDAR, a flag schedule) -> :class:`~rowpilot.sim.field.Field`.
- :mod:`rowpilot.sim.world`: :class:`~rowpilot.sim.world.World`, the tank in
  the field with its spinning LIDAR. The stable API other commands build on::

      from rowpilot.sim.field import load_field, Field, DEFAULT_FIELD
      from rowpilot.sim.world import World
      world = World(field, seed=0)
      meas = world.advance(dt, left, right)   # [(angle CCW deg, mm; 0 = no return)], in sample order
      world.time, world.pose, world.flags(), world.collisions

- :mod:`rowpilot.app.sessions.sim`: :class:`~rowpilot.app.sessions.sim.Simulation`, the
  lockstep loop binding a World to a tree (``rowpilot sim``), with
  :mod:`~rowpilot.sim.metrics`, :mod:`~rowpilot.app.live.sim` and
  :mod:`~rowpilot.sim.plot` for what it reports.
- :mod:`rowpilot.sim.geometry`, :mod:`rowpilot.sim.robot`,
  :mod:`rowpilot.sim.lidar`: ray casting and footprint clearance, tank
  kinematics, the sensor's timing, noise and byte stream.
"""
