"""SeenAcross and AislesLeft on the blackboard: the lines seen from the aisles, an aisle left unpicked."""

from __future__ import annotations

import pytest

from rowpilot.behaviours.across import AislesLeft, AskToPutIn, SeenAcross
from rowpilot.behaviours.testing import LeafHarness, Status
from rowpilot.core import keys
from rowpilot.estimation.across import NO_ACROSS
from rowpilot.estimation.localiser import Lattice, Pose
from rowpilot.estimation.plantlines import Line, PlantLines

LATTICE = Lattice(0.9, 1.7, 0.0, 20.0)


def _scan(t: float) -> PlantLines:
    return PlantLines(0.0, tuple(Line(v, 40, -2.0, 2.0) for v in (0.45, -0.45, -1.25, -2.15)), t, True)


def _left(across: object) -> LeafHarness:
    """AislesLeft over ``across`` (a harness of its own: it starts the blackboard afresh)."""
    return LeafHarness(AislesLeft(), {keys.FIELD_ACROSS: across, keys.POSE_LATTICE: LATTICE})


def test_seen_across_gathers_once_per_scan_and_aisles_left_names_the_aisle_never_picked() -> None:
    # run=0: a scan in an aisle is a visit (the run along it counted: tests/estimation/test_across.py)
    seen = LeafHarness(SeenAcross(confirm=3, run=0.0), {keys.POSE: Pose(2.0, 0.0, 0.0), keys.ROW_LINES: _scan(0.0),
                                                        keys.POSE_LATTICE: LATTICE, keys.POSE_AISLE: 0})
    assert seen.get(keys.FIELD_ACROSS) == NO_ACROSS
    for _ in range(5):  # the same scan ticked again counts once
        assert seen.tick() == Status.SUCCESS
    once = seen.get(keys.FIELD_ACROSS)
    for t in (0.1, 0.2):
        seen.set_key(keys.ROW_LINES, _scan(t))
        seen.tick()
    thrice = seen.get(keys.FIELD_ACROSS)
    seen.set_key(keys.POSE, Pose(4.0, -1.7, 0.0))  # in aisle 1 at last
    seen.set_key(keys.POSE_AISLE, 1)
    seen.set_key(keys.ROW_LINES, _scan(0.3))
    seen.tick()
    picked = seen.get(keys.FIELD_ACROSS)
    assert _left(once).tick() == Status.FAILURE
    h = _left(thrice)
    assert h.tick() == Status.SUCCESS and "aisles 1 " in h.leaf.feedback_message
    assert _left(picked).tick() == Status.FAILURE
    assert _left(None).tick() == Status.FAILURE


def test_aisles_left_refuses_a_corridor_narrower_than_wide() -> None:
    with pytest.raises(ValueError):
        AislesLeft(narrow=1.5, wide=0.5)


def test_ask_to_put_in_names_the_aisle_left_nearest_the_robot_for_the_call_standing() -> None:
    from rowpilot.estimation.across import Across
    from rowpilot.core.values import PutIn

    # lines in pitches (1.7 m): aisles 2 and 5 seen (corridors 0.9 m wide), never visited; the robot in aisle 6
    lines = tuple(v / 1.7 for k in (2, 5) for v in (-k * 1.7 + 0.45, -k * 1.7 - 0.45))
    across = Across(lines, frozenset({0, 1, 3, 4, 6}))
    h = LeafHarness(AskToPutIn(), {keys.FIELD_ACROSS: across, keys.POSE_LATTICE: LATTICE, keys.POSE_AISLE: 6,
                                   keys.HELP_ANSWERS: 3})
    assert h.tick() == Status.SUCCESS and h.get(keys.POSE_PUT_IN) == PutIn(5, 3)
    h.set_key(keys.POSE_AISLE, 1)
    assert h.tick() == Status.SUCCESS and h.get(keys.POSE_PUT_IN) == PutIn(2, 3)
    h.set_key(keys.FIELD_ACROSS, across._replace(visited=frozenset(range(7))))
    assert h.tick() == Status.FAILURE and h.get(keys.POSE_PUT_IN) == PutIn(2, 3)  # nothing left: untouched
