"""A flag the field mission cannot act on is a call for help, never ignored: GoHome without a known place."""

from __future__ import annotations

from pathlib import Path

from rowpilot.app.sessions.sim import STOP, Simulation
from rowpilot.core import keys
from rowpilot.sim.field import load_field
from rowpilot.trees import FIELD_MISSION

# Put down 12 m into 40 m beds, beyond the LIDAR's reach of either bed end, the basket full at once:
# the robot does not know how far along its aisle it is, so it cannot plan the way home; picking
# on for 30 s does not bring a bed end into sight either.
FIELD = """\
name: deep_in_the_aisle
beds: {count: 3, width: 0.80, length: 40.0}
margin: 0.90
aisle_width: 0.90
headland: 2.0
start: {aisle: 0, x: 12.0, heading: 0}
home: {aisle: 0, x: -1.0}
flags:
  - {flag: basketFull, from: 1.0, to: 40.0}
duration: 46
"""


def test_go_home_that_cannot_plan_its_route_calls_for_help_and_stands(tmp_path: Path) -> None:
    path = tmp_path / "deep.yaml"
    path.write_text(FIELD)
    field = load_field(path)
    sim = Simulation(field, FIELD_MISSION, seed=0)
    calls, moved_while_calling, after = [], 0.0, []
    last = sim.world.pose
    for _ in range(int(field.duration * sim.rate)):
        sim.step()
        x, y, _ = sim.world.pose
        call = sim.runner.get(keys.HELP)
        if call is not None:
            if not calls:
                calls.append((sim.world.time, call))
            elif sim.world.time > calls[0][0] + 1.0:  # (the stop takes the treads a moment)
                moved_while_calling += abs(x - last[0]) + abs(y - last[1])
                assert tuple(sim.runner.get(keys.MOTORS)) == (STOP, STOP)
        elif calls and sim.world.time > 40.5:
            after.append(x)
        last = (x, y)
    sim.close()
    assert calls, "the flag was ignored: no call for help"
    t, call = calls[0]
    assert 31.0 <= t <= 32.0 and "go home" in call.reason  # picking went on for 30 s (it might see a bed end)
    assert moved_while_calling < 0.01
    # the flag cleared, the call ends by itself and the robot picks on
    assert after and after[-1] - after[0] > 0.3
