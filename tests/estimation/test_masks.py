"""estimation/masks.py answers exactly what numpy's own functions answer, for every 1-D mask."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from rowpilot.estimation.masks import any_set, first_set, set_indices

masks = st.lists(st.booleans(), min_size=0, max_size=400).map(lambda bits: np.array(bits, dtype=bool))


@settings(max_examples=300, deadline=None)
@given(masks)
def test_any_set_is_numpys_any(mask: np.ndarray) -> None:
    assert any_set(mask) is bool(mask.any())


@settings(max_examples=300, deadline=None)
@given(masks.filter(lambda m: m.size > 0))
def test_first_set_is_numpys_argmax(mask: np.ndarray) -> None:
    assert first_set(mask) == int(np.argmax(mask))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.integers(-3, 3), min_size=0, max_size=400).map(np.array))
def test_set_indices_is_flatnonzero_value_and_type(values: np.ndarray) -> None:
    got, want = set_indices(values), np.flatnonzero(values)
    assert got.dtype == want.dtype and got.tolist() == want.tolist()


def test_the_edges_a_scan_gives() -> None:
    none, last = np.zeros(360, dtype=bool), np.zeros(360, dtype=bool)
    last[-1] = True
    assert not any_set(none) and not any_set(np.zeros(0, dtype=bool))
    assert any_set(last) and first_set(last) == 359 and first_set(none) == 0
    assert set_indices(last).tolist() == [359]
