"""The LIDAR table's per-packet work: LidarIn's inner loop, apart from the leaf so the build compiles it.

``rowpilot/compiled.py`` compiles this module with mypyc; the loop runs for
every packet (about ten a tick in the simulator). The values are the
decoder's ints and the leaf's ``max_range`` as given (an int, or whatever
the tree file set), so the table holds what the plain loop stored.
"""

from __future__ import annotations

from typing import Any

__all__ = ["write_steady"]


def write_steady(measurements: list[tuple[int, int]], steady: int, now: float, table: list[Any], array: Any,
                 stamps: Any, max_range: Any, masks: list[int], quirk: Any) -> int:
    """Write a tick's packets into ``table`` (and ``array``, its mirror) and stamp the first ``steady`` at ``now``.

    A distance of 0 (no return) or beyond ``max_range`` is stored as
    ``max_range``; an angle is written to the array only when its distance
    changes. With ``quirk`` (the original sensor's), a packet for angle 1
    leaves angle 0's distance there. Returns the feeler windows whose angles
    changed: the bitwise or of their ``masks``.
    """
    changed = 0
    i = 0
    stamp: object = now  # boxed once: a float object per packet was the loop's allocation
    for angle, d in measurements:
        if i < steady:
            stamps[angle] = stamp
        i += 1
        distance: Any = d
        if distance == 0 or distance > max_range:
            distance = max_range
        if table[angle] != distance:  # the array mirrors the list (LidarIn.setup): it changes only with it
            table[angle] = array[angle] = distance
            changed |= masks[angle]
        if angle == 1 and quirk:
            if table[1] != table[0]:
                table[1] = array[1] = table[0]
                changed |= masks[1]
    return changed
