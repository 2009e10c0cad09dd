"""Metrics in curved and ragged fields (field coordinates), and the calls for help they count."""

from __future__ import annotations

import math

import pytest

from rowpilot.core.values import Help
from rowpilot.sim.field import load_field
from rowpilot.sim.metrics import Metrics, summary_text
from rowpilot.sim.world import World

FIELD = """
beds: {count: 3, width: 0.8, length: 12.0, radius: RADIUS, ragged: 0.4}
aisle_width: 0.9
headland: 2.0
start: {aisle: 1, x: -0.8, offset: 0.05, heading: 0}
home: {aisle: 0, x: -1.0}
"""


def drive(field, metrics, world, path, dt=0.01, call_at=None):
    """Put the robot on each (s, n, heading offset) of ``path`` in turn, one tick each."""
    for i, (s, n, dh) in enumerate(path):
        x, y = field.from_field(s, n)
        st = world.tank.state
        st.x, st.y, st.heading = x, y, field.direction(s) + dh
        world.time += dt
        call = None
        if call_at is not None and call_at[0] <= i < call_at[1]:
            call = Help("blocked", math.nan, math.nan, None, call_at[0] * dt)
        metrics.update(world, "Picking", None, frozenset(), call)


@pytest.mark.parametrize("radius", [30.0, -30.0])
def test_an_aisle_driven_along_its_curved_centre_line_is_completed_with_the_offset_as_cross_track(
        write_field, radius: float) -> None:
    f = load_field(write_field(FIELD.replace("RADIUS", str(radius))))
    world, m = World(f), Metrics(f)
    n = -f.pitch + 0.05  # 5 cm left of aisle 1's centre line
    steps = 1500
    drive(f, m, world, [(-0.8 + 14.6 * i / steps, n, 0.02) for i in range(steps + 1)], call_at=(300, 500))
    r = m.result(world.time, [], 1, None, world.pose)
    assert r["aisles_completed"] == 1 and r["aisle_runs"][0]["aisle"] == 1
    assert r["cross_track_interior_cm"]["rms"] == pytest.approx(5.0, abs=0.01)
    assert r["heading_error_interior_deg"]["rms"] == pytest.approx(math.degrees(0.02), abs=0.06)  # (to 0.1 deg)
    assert r["left_field"] is None and r["final_pose"]["region"] == "headland far"
    # the distance is along the arc at n: 14.6 m of s scaled to the line's radius
    assert r["distance_m"] == pytest.approx(14.6 * abs(radius - n) / abs(radius), rel=1e-3)
    (call,) = r["interventions"]
    assert call["t"] == pytest.approx(3.01) and call["resolved_s"] == pytest.approx(2.0, abs=0.011)
    assert r["m_per_intervention"] == pytest.approx(r["distance_m"], abs=0.1)
    assert "calls for help         1" in summary_text(r)


def test_driving_off_a_curved_field_is_leaving_it(write_field) -> None:
    f = load_field(write_field(FIELD.replace("RADIUS", "40")))
    world, m = World(f), Metrics(f)
    drive(f, m, world, [(-0.8 - 0.01 * i, -f.pitch, math.pi) for i in range(200)])
    r = m.result(world.time, [], 0, None, world.pose)
    assert r["left_field"] is not None and r["left_field"]["t"] == pytest.approx(1.21, abs=0.02)
