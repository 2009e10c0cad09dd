"""When a LIDAR reading may be used: the one freshness rule.

``LidarIn`` stamps every table angle with the bound clock's time when a packet
for it arrives (``/lidar/stamps``; -inf for an angle never seen). A leaf that
uses table angles uses only those whose stamp is within ``stale_after`` of
now; with no clock bound (capture replay without ``clock``) nothing is judged
stale, as the original robot had no clock.
"""

from __future__ import annotations

import numpy as np

#: Seconds after which a table angle no longer counts (LidarIn's default ``stale_after``).
STALE_AFTER = 0.5


def fresh_mask(stamps: np.ndarray, now: float | None, stale_after: float = STALE_AFTER) -> np.ndarray:
    """A bool array over ``stamps``: True where the angle was refreshed within ``stale_after`` of ``now``."""
    if now is None:
        return np.ones(stamps.shape, dtype=bool)
    return (now - stamps) <= stale_after
