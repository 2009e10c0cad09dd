"""The simulator's output for a seed is pinned: a scripted drive must give the same digest as ever.

Making the simulator faster must not change a simulated run by a bit
(README, Performance). A fixed command script, with no tree in the loop
(trees change; this pins the world alone), drives the tank through cruise,
arcs, rests, a spin, contact with the plants, pushing while pinned and
backing off, on the shipped fields (plant lines, single plants), a tank with
acceleration, slip and skid, and a field with a LIDAR mounted off-centre,
turning clockwise, and a crate that comes and goes. Everything a run yields
goes into the digest: each tick's (angle, mm) packets and sample times, the
bytes the line delivers, the pose, collisions, and the metrics.

If a change alters a digest on purpose (a new sensor model, say), say so in
the commit and write the new digests here; a speed-up never may.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from rowpilot.sim.field import FIELDS_DIR, load_field
from rowpilot.sim.lidar import LidarByteSource
from rowpilot.sim.metrics import Metrics
from rowpilot.sim.world import World

# A crate appears 0.6 m ahead of the start for 1.5 s; the LIDAR sits 12 cm ahead and 3 cm right of
# the reference point, turns clockwise and starts at 90 degrees.
OFFSET_CW = """
beds: {count: 4, width: 0.8, length: 6.0}
aisle_width: 0.9
headland: 2.0
plants: {layout: edges}
obstacles:
  - {name: crate, box: [1.4, -0.2, 1.7, 0.2], from: 1.0, to: 2.5}
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {offset: [0.12, -0.03], rotation: cw, start_angle: 90, noise: 0.01, dropout: 0.02, missed: 0.01}
"""

# Written by the simulator as it was before its speed-ups (commit f55c5e5), seed 3. Issue 20 added three
# keys to the metrics (interventions, m_per_intervention, aisles_covered: [], null, 0 here); without them the
# digests are f55c5e5's exactly (b86e42a4..., 82de3e87..., 7728c522..., c1222644...), so the world, its
# packets and every other metric are as they were.
GOLDEN = {
    "default.yaml": "01032cdcff8e08139af1d73a6fec65f55ea91ce5addbf531499dd24c745900c4",
    "plants.yaml": "3b4ea5bbb81daafe0fcb22c950eb7dacc4e1e5678729bb0c5f192a3d0c58ea47",
    "tank_worst.yaml": "710dd3a54102c6e4b3f55bc04f3ae83e6844e9358100086f579eb62d30de066d",
    "offset_cw.yaml": "a51acb8e2ce3a30d60330c98e701375709e1f97c427b2b2a0879b315fd401899",
}

# sim/fields/variants/nav_tank_worst.yaml as written when the digests were taken: acceleration
# 0.5 m/s^2, slip 0.1, skid 1.5; 0.75 m aisles, 1.5 m headlands.
TANK_WORST = """
name: tank_worst
beds: {count: 7, width: 0.80, length: 10.0}
margin: 0.90
start: {aisle: 0, x: 0.5, heading: 0}
home: {aisle: 0, x: -1.0}
lidar: {noise: 0.01, dropout: 0.005, missed: 0.002}
duration: 700
aisle_width: 0.75
headland: 1.5
robot: {accel: 0.5, slip: 0.1, skid: 1.5}
"""
WRITTEN = {"offset_cw.yaml": OFFSET_CW, "tank_worst.yaml": TANK_WORST}

# (seconds, left, right): cruise, arc left, the controller's stop, the formula's zero, a spin, ahead
# fast until contact and on (pushing while pinned), back off, rest.
SCRIPT = ((3.0, 70, 70), (1.0, 60, 80), (1.0, 90, 90), (1.0, 95, 95), (1.5, 40, 140), (5.0, 60, 60),
          (2.0, 125, 125), (1.0, 90, 90), (2.0, 80, 50), (3.0, 55, 58))


def drive(field_path: Path, seed: int = 3) -> tuple[str, dict]:
    field = load_field(field_path)
    world = World(field, seed=seed)
    line = LidarByteSource(field.lidar, lambda: world.time)
    metrics = Metrics(field)
    h = hashlib.sha256()
    stats = {"ticks": 0, "pinned_ticks": 0, "bytes": 0}
    tick = 0
    for seconds, left, right in SCRIPT:
        end = world.time + seconds
        while world.time < end - 1e-9:
            dt = 0.0071 if tick % 7 == 3 else 0.01  # uneven steps: packets split across reads
            meas = world.advance(dt, left, right)
            line.push(meas, world.sample_times)
            got = line.read()
            metrics.update(world, "Picking", None, world.flags())
            x, y, heading = world.pose
            h.update(repr((meas, world.sample_times, round(x, 6), round(y, 6), round(heading, 6))).encode())
            h.update(got)
            stats["ticks"] += 1
            stats["pinned_ticks"] += world.in_contact
            stats["bytes"] += len(got)
            tick += 1
    result = metrics.result(world.time, world.collisions, None, None, world.pose)
    h.update(json.dumps(result, sort_keys=True).encode())
    stats["collisions"] = len(world.collisions)
    return h.hexdigest(), stats


@pytest.mark.parametrize("name", sorted(GOLDEN))
def test_a_scripted_drive_gives_the_pinned_digest(name: str, write_field) -> None:
    path = write_field(WRITTEN[name], name) if name in WRITTEN else FIELDS_DIR / name
    digest, stats = drive(path)
    # the script does what it is for: contact, pinned ticks, and a LIDAR stream
    assert stats["collisions"] >= 1 and stats["pinned_ticks"] >= 20, stats
    assert stats["bytes"] > 150_000, stats
    assert digest == GOLDEN[name], f"{name}: the simulator's output changed (digest {digest})"
