"""What the field mission says of itself at the end of a run (app/sessions/sim.py's mission_end)."""

from __future__ import annotations

from typing import Any

from rowpilot.app.sessions.sim import mission_end
from rowpilot.core import keys
from rowpilot.core.values import Help


def said(**values: Any) -> dict[str, Any] | None:
    return mission_end(lambda key: values.get(key))


def test_done_calling_for_help_or_still_at_work() -> None:
    end = said(**{keys.FIELD_STATE: "END", keys.AISLES_DONE: 8})
    assert end == {"said": "done: at the field's end after 8 aisles", "state": "END", "aisles_done": 8, "help": None}
    end = said(**{keys.FIELD_STATE: "END", keys.AISLES_DONE: 5, keys.FIELD_END: "the field's end on both sides, 5 aisles"})
    assert end is not None and end["said"] == "done: at the field's end after 5 aisles (the field's end on both sides, 5 aisles)"
    call = Help("field's end unclear: no next aisle seen", 1.0, 2.0, 3, 400.0)
    end = said(**{keys.FIELD_STATE: "TURN", keys.AISLES_DONE: 2, keys.HELP: call})
    assert end is not None and end["said"] == "calling for help: field's end unclear: no next aisle seen"
    end = said(**{keys.FIELD_STATE: "TURN", keys.AISLES_DONE: 2, keys.MODULE: "Picking", keys.TURN_PHASE: "CROSS"})
    assert end is not None and end["said"] == "at work: Picking, field TURN, turn CROSS"


def test_a_tree_without_the_field_mission_s_state_says_nothing() -> None:
    assert said(**{keys.ROWS_PICKED: 3}) is None
