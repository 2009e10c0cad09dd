"""Real serial devices: LIDAR and motor drivers, flag sources, safety, and device emulators.

- :mod:`~rowpilot.hardware.lidar`: ``ascii`` and ``rplidar`` ByteSources.
- :mod:`~rowpilot.hardware.motors`: ``servo-bridge``, ``sabertooth`` (Packetized Serial) and ``sabertooth-simple`` MotorSinks.
- :mod:`~rowpilot.hardware.flags`: flags from a serial controller and from keys.
- :mod:`~rowpilot.hardware.safety`: motor holds and the tick schedule.
- :mod:`~rowpilot.hardware.link`: unplug detection (stop first, then close) and reconnection with backoff.
- :mod:`~rowpilot.hardware.emulators`: the devices on pseudo-terminals (tests, ``sim serve``);
  :mod:`~rowpilot.hardware.socket_device` serves one over TCP (``socket://``).

Wire formats live in :mod:`rowpilot.core.wire`, shared with the simulator. Nothing
here imports :mod:`rowpilot.sim`.
"""
