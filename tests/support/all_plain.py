"""Every fast path's plain reference at once: the plainest run there is, for the long runs of tests/test_compiled.py.

Each family of fast paths has its own plain references and its own short
differential runs (tests/test_fast_paths.py, tests/behaviours/test_fast_leaves.py,
tests/behaviours/test_fast_small.py, tests/sim/test_fast_world.py), which say
which family differs when one does. The long runs (whole fields, home and back)
are made once: the shipped build, compiled with every fast path, against the
sources with every plain reference patched in. A difference in any family shows
there; the short runs then name it.
"""

from __future__ import annotations

from typing import Any

from tests import plain_paths
from tests.behaviours import plain_leaves, plain_small
from tests.sim import plain_world


def patch(monkeypatch: Any) -> None:
    """Patch every plain reference in. ``MotorsOut.update`` has two (the small paths' and the LIDAR paths'
    older one): the older one, patched last, is the plainer."""
    plain_small.patch(monkeypatch)
    plain_leaves.patch(monkeypatch)
    plain_world.patch(monkeypatch)
    plain_paths.patch(monkeypatch)
