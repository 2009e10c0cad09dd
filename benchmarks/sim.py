"""Simulator speed: the headless mission against real time, and full LIDAR scans per second.

    python benchmarks/sim.py [--duration S] [--scans N]

Prints figures for the README; it asserts nothing. The targets: headless
``rowpilot sim`` with mission.yaml at 100 Hz at least 20x real time, and a
full 360-ray scan of the default field at least 2,000 scans/s, exact (every
ray checked against a plain-Python reference, to the millimetre).
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import time
from importlib.metadata import version

import numpy as np

from rowpilot.sim.field import DEFAULT_FIELD, FIELDS_DIR, load_field
from rowpilot.sim.geometry import RayCaster, reference_distance
from rowpilot.sim.session import Simulation
from rowpilot.sim.world import World
from rowpilot.trees import MISSION


def bench_scans(name: str, n: int) -> tuple[float, int, int]:
    """(scans/s, rays checked, rays differing by a millimetre or more) for full scans from aisle poses."""
    field = load_field(FIELDS_DIR / name)
    caster = RayCaster(field.segments, field.circles, field.lidar.range)
    rng = np.random.default_rng(0)
    poses = [(float(rng.uniform(0.5, 9.5)), -float(rng.integers(0, field.bed_count - 1)) * field.pitch
              + float(rng.uniform(-0.2, 0.2)), float(rng.uniform(-0.3, 0.3))) for _ in range(50)]
    degrees = np.radians(np.arange(360))
    # exactness, on every pose
    bad = 0
    segs, circ = field.segments.tolist(), field.circles.tolist()
    for x, y, h in poses:
        caster.follow(x, y)
        got = caster.cast(np.array([x]), np.array([y]), h + degrees)
        want = np.array([reference_distance(segs, circ, field.lidar.range, x, y, a) for a in (h + degrees).tolist()])
        both = np.isfinite(got) & np.isfinite(want)
        bad += int(np.sum(np.isfinite(got) != np.isfinite(want)))
        bad += int(np.sum(np.rint(got[both] * 1000) != np.rint(want[both] * 1000)))
    # speed: full scans, the pose changing every scan (culling follows it)
    start = time.perf_counter()
    for i in range(n):
        x, y, h = poses[i % len(poses)]
        caster.follow(x, y)
        caster.cast(np.array([x]), np.array([y]), h + degrees)
    elapsed = time.perf_counter() - start
    return n / elapsed, 360 * len(poses), bad


def bench_mission(name: str, duration: float) -> tuple[float, dict]:
    sim = Simulation(load_field(FIELDS_DIR / name), MISSION, rate=100.0, seed=0)
    result = sim.run(duration)
    return result["real_time_factor"], result


def bench_parts(ticks: int = 3000) -> tuple[float, float]:
    """Median-free averages: (tree tick us, world step us) over a run in the first aisle."""
    sim = Simulation(load_field(DEFAULT_FIELD), MISSION, rate=100.0, seed=0)
    runner, world = sim.runner, sim.world
    tree = step = 0.0
    for _ in range(ticks):
        t0 = time.perf_counter()
        runner.tick()
        t1 = time.perf_counter()
        meas = world.advance(sim.dt, sim.motors.left, sim.motors.right)
        sim.lidar.push(meas, world.sample_times)
        t2 = time.perf_counter()
        tree += t1 - t0
        step += t2 - t1
    return tree / ticks * 1e6, step / ticks * 1e6


def bench_advance(n: int = 5000) -> float:
    """us per World.advance(0.002 s): the step rowpilot sim serve takes every 2 ms in real time."""
    world = World(load_field(DEFAULT_FIELD), seed=0)
    start = time.perf_counter()
    for _ in range(n):
        world.advance(0.002, 70, 70)
    return (time.perf_counter() - start) / n * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=300.0, help="simulated seconds of the mission run (default 300)")
    ap.add_argument("--scans", type=int, default=5000, help="full scans to time (default 5000)")
    args = ap.parse_args()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"numpy {np.__version__}, py_trees {version('py_trees')}")

    factor, r = bench_mission("default.yaml", args.duration)
    print(f"mission.yaml, default field, {args.duration:.0f} s at 100 Hz, headless: {r['wall_time']:.2f} s wall, "
          f"{factor:.1f}x real time (target >= 20x)")
    start = time.perf_counter()
    cli = subprocess.run([sys.executable, "-m", "rowpilot", "sim", "--duration", str(args.duration), "-q"],
                         capture_output=True, text=True)
    wall = time.perf_counter() - start
    print(f"  the same as `rowpilot sim` (process start, imports, loading included): {wall:.2f} s, "
          f"{args.duration / wall:.1f}x real time" + ("" if cli.returncode == 0 else f" (exit {cli.returncode})"))
    tree_us, world_us = bench_parts()
    print(f"  per tick in the first aisle: tree {tree_us:.0f} us, world (10 ms: kinematics, ~10 rays, noise, bytes) "
          f"{world_us:.0f} us")
    factor, r = bench_mission("plants.yaml", args.duration)
    print(f"mission.yaml, plant-by-plant field ({len(load_field(FIELDS_DIR / 'plants.yaml').circles)} plants): "
          f"{factor:.1f}x real time")
    for name in ("default.yaml", "plants.yaml"):
        rate, rays, bad = bench_scans(name, args.scans)
        target = " (target >= 2,000)" if name == "default.yaml" else ""
        print(f"full 360-ray scans, {name}: {rate:,.0f} scans/s{target}; exact: {rays - bad} of {rays} rays "
              f"equal to the reference to the millimetre")
    print(f"World.advance(0.002 s) (rowpilot sim serve's real-time step): {bench_advance():.0f} us")


if __name__ == "__main__":
    main()
