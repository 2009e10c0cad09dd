"""mission.yaml's simulated run for a seed is pinned: the faithful mission on a fixed field, digest for digest.

Making the tick cheaper (the LIDAR path, the motor leaf, the engine) must not
change a simulated run by a bit: a 40 s run of ``mission.yaml`` (Picking,
Idle while the arm is busy, GoHome once the basket is full; a clock bound,
so the scan proof and the freshness rule run too) must record the capture and
the trace it recorded before those speed-ups (commit f55c5e5). The field is
written here, not read from ``sim/fields``, so a change to a shipped field
does not move the digest; a change to the simulator's world model does (it is
pinned on its own too). The faithful mission never changes silently (README,
Faithful first); if it must, say so in the commit and write the new digest
here. A speed-up never may. (tests/test_fast_paths.py compares the field
mission, which is still changing, with the plain formulations instead.)
"""

from __future__ import annotations

import dataclasses
import hashlib
import io

from rowpilot.sim.field import FlagWindow, load_field
from rowpilot.app.sessions.sim import Simulation
from rowpilot.trees import MISSION

# sim/fields/default.yaml's geometry, robot and LIDAR as they were when the digest was taken.
FIELD = """
beds: {count: 7, width: 0.80, length: 10.0}
aisle_width: 0.90
headland: 2.0
margin: 0.90
plants: {layout: edges}
obstacles: []
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
robot: {tread_speed: 0.5, track_width: 0.40, length: 0.60, width: 0.50,
        command: {neutral: 95, span: 70, deadband: [90, 95]}, accel: null, slip: 0.0, skid: 1.0}
lidar: {baud: 115200, range: 3.0, min_range: 0.10, offset: [0.0, 0.0], rotation: ccw, start_angle: 0,
        noise: 0.01, dropout: 0.005, missed: 0.002}
flags: []
"""

# sha256 of the capture then the trace, written at commit f55c5e5 (and the same on main before the speed-ups).
GOLDEN = "fa8153ed04e11e4d03f73dd2d3064b146119a35b90d488a28dfdcf5e67eba65b"


def run_digest(path) -> str:
    field = dataclasses.replace(load_field(path), flags=(FlagWindow("armBusy", 3.0, 4.0), FlagWindow("basketFull", 25.0, None)))
    record, trace = io.StringIO(), io.StringIO()
    sim = Simulation(field, MISSION, seed=3, record=record, trace=trace)
    sim.run(40.0)
    sim.close()
    digest = hashlib.sha256(record.getvalue().encode())
    digest.update(trace.getvalue().encode())
    return digest.hexdigest()


def test_mission_yaml_records_what_it_recorded_before_the_speed_ups(write_field) -> None:
    assert run_digest(write_field(FIELD)) == GOLDEN
