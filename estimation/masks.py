"""Tests of 1-D boolean masks without numpy's Python-level wrappers.

On numpy 2 ``mask.any()`` goes through ``numpy/_core/_methods.py`` and
``np.argmax`` / ``np.flatnonzero`` through array-function dispatch: about
3 µs each on a scan's few hundred points, against well under 1 µs for the
array's own C methods used here (``argmax``, ``nonzero``). The results are the
same: ``argmax`` of a bool array is the first True (0 when none is), and
``nonzero()[0]`` of a 1-D array is ``flatnonzero``'s int64 index array.
The obstacle, headland and line-finding code asks these several times a tick.
"""

from __future__ import annotations

import numpy as np

__all__ = ["any_set", "first_set", "set_indices"]


def any_set(mask: np.ndarray) -> bool:
    """``bool(mask.any())`` of a 1-D bool array."""
    return mask.shape[0] > 0 and bool(mask[mask.argmax()])


def first_set(mask: np.ndarray) -> int:
    """``int(np.argmax(mask))`` of a non-empty 1-D bool array: the first True, 0 when none is."""
    return int(mask.argmax())


def set_indices(mask: np.ndarray) -> np.ndarray:
    """``np.flatnonzero(mask)`` of a 1-D array: the indices of its nonzero entries."""
    return mask.nonzero()[0]
