"""What the tests share: helpers written once and imported, never copied between test files.

- ``waiting``: ``wait_until`` for things that happen on other threads or processes.
- ``devices``: emulated devices on pseudo-terminals (the ``devices`` fixture, registered by
  tests/conftest.py) and ``wall``, the aisle the emulated LIDARs see.
- ``runs``: the ``rowpilot run`` helpers (a Demo tree with an extra leaf, timers, stop times).
- ``files``: writing test files (dedented) and the error line a tree file gives.
- ``ports``: free TCP ports.
- ``leaves``: leaves that misbehave on purpose (trees name them ``tests.support.leaves:Name``).
- ``state``, ``recorded_run``, ``compiled_run``, ``reference_robot``, ``field_points``,
  ``groot2_client``: the comparison and reference helpers several test folders use.
"""
