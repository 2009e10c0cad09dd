"""Simulator speed: headless runs against real time, where a tick's time goes, full LIDAR scans per second.

    python benchmarks/sim.py [--duration S] [--scans N] [--rounds N] [--against PYTHON] [--pure]
    python benchmarks/sim.py --world [--rounds N]     # only the 2D and MuJoCo worlds side by side
    python benchmarks/sim.py --parts                  # only where a tick goes (tree, world, line, metrics, recording)

Issue 19's figures, side by side with another checkout (``--against``: say
``git worktree add /tmp/base <commit>``, ``pip install -e .`` there, and pass
``/tmp/base/.venv/bin/python``): the field mission's tree tick on the default
field (CPU µs of ``runner.tick()`` over the run ``rowpilot sim --duration 300``
makes, targets ≤ 50 µs), and ``rowpilot sim --duration 300`` as a process, the
real-time factor it reports (target ≥ 100×).

Prints figures for docs/maintainers/performance.md; it asserts nothing. The targets: headless
``rowpilot sim`` at 100 Hz at least 100x real time on the default field
with the default mission (issue 11), and a full 360-ray scan of the default
field at least 2,000 scans/s, exact (every ray checked against a
plain-Python reference, to the millimetre).

The real-time factors are simulated seconds per CPU second of the run
(``Simulation.run`` alone: no imports, no tree loading), each run in a
fresh process, ``--rounds`` rounds, printed as median (min-max). With
``--against PYTHON`` (the interpreter of another checkout, say the commit
before a change, installed with ``pip install -e .``) every run is made
with both, alternately, and the ratio of the medians printed: the machine's
drift then hits both alike. ``--pure`` does the same with this interpreter
importing the compiled modules' sources (``rowpilot/compiled.py``): the
compiled build against the same code interpreted.

The worlds' section (all of it with ``--world``, and at the end of a full
run when the ``mujoco`` extra is installed): plain ``rowpilot sim`` (the
default field, the field mission, 800 s) in the 2D world and in the MuJoCo
world (target: at least 20x real time on one core), each a fresh process,
simulated s per CPU s of ``Simulation.run``; what a MuJoCo tick costs
(physics steps, rays, the rest of ``advance``); and the MuJoCo tank's
measured cruise speed against the motor mapping and its pivot rate against
the track width's (the skid the contacts give); parked on 6 deg slopes with
the motors stopped, how fast it creeps, and how far past its target a wheel
spins pivoting from rest (docs/mujoco.md, "Standing still on a slope").
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time
from importlib.metadata import version

import numpy as np

from rowpilot.sim.field import DEFAULT_FIELD, FIELDS_DIR, Field, load_field
from rowpilot.sim.geometry import RayCaster, reference_distance
from rowpilot.app.sessions.sim import Simulation
from rowpilot.sim.world import World
from rowpilot.trees import FIELD_MISSION, MISSION

#: name -> (tree, field file, simulated seconds, keep the field's flag schedule)
RUNS = {
    "mission.yaml, default field, 300 s": (MISSION, "default.yaml", 300.0, True),
    "mission.yaml, default field, first 50 s (driving; it collides at 55 s and is pinned after)": (
        MISSION, "default.yaml", 50.0, True),
    "field_mission.yaml, default field, 800 s (plain `rowpilot sim`: the field's duration; GoHome from 150 s)": (
        FIELD_MISSION, "default.yaml", 800.0, True),
    "field_mission.yaml, default field, 300 s (`rowpilot sim --duration 300`'s run; GoHome from 150 s)": (
        FIELD_MISSION, "default.yaml", 300.0, True),
    "field_mission.yaml, default field, 600 s (GoHome from 150 s)": (FIELD_MISSION, "default.yaml", 600.0, True),
    "field_mission.yaml, default field, first 100 s (no GoHome)": (FIELD_MISSION, "default.yaml", 100.0, False),
    "mission.yaml, plants.yaml (529 plants), 300 s": (MISSION, "plants.yaml", 300.0, True),
}


QUICK_S = 5.0  # --quick: every run this many simulated seconds at most (a smoke run, not figures)


def child(name: str, quick: bool = False, world: str = "2d") -> None:
    """One run, in this process: prints {"sim_s", "cpu_s"} as JSON (the parent runs this script)."""
    tree, field_name, duration, flags = RUNS[name]
    duration = min(duration, QUICK_S) if quick else duration
    field = load_field(FIELDS_DIR / field_name)
    if not flags:
        field = dataclasses.replace(field, flags=())
    # (world= only when asked: --against may run a checkout older than the worlds)
    sim = Simulation(field, tree, rate=100.0, seed=0, **({} if world == "2d" else {"world": world}))
    runner = sim.runner
    tick, spent = runner.tick, [0]
    clock = time.thread_time_ns  # CPU time: another job's preemption is not counted

    def timed() -> None:  # the tree's tick alone (Simulation.step calls runner.tick)
        t0 = clock()
        tick()
        spent[0] += clock() - t0

    runner.tick = timed  # type: ignore[method-assign]
    start = time.process_time()
    result = sim.run(duration)
    cpu = time.process_time() - start
    ticks = max(1, round(result["sim_time"] * sim.rate))
    print(json.dumps({"sim_s": result["sim_time"], "cpu_s": cpu, "tick_us": spent[0] / ticks / 1000}))


#: The interpreter's label for "this interpreter, the compiled modules' sources" (--pure).
PURE = "the sources (ROWPILOT_PURE_PYTHON=1)"


def real_time_factors(rounds: int, pythons: list[str], quick: bool = False) -> dict[str, dict[str, list[float]]]:
    """name -> python -> the real-time factor of each round (the interpreters alternate within a round).

    :data:`PURE` among ``pythons`` is this interpreter importing the compiled modules' sources."""
    from rowpilot import compiled  # (here, not at the top: --against may run a checkout older than it)

    out: dict[str, dict[str, list[float]]] = {n: {p: [] for p in pythons} for n in RUNS}
    ticks.update({n: {p: [] for p in pythons} for n in RUNS})
    base_env = {k: v for k, v in os.environ.items() if k != compiled.ENV}
    for r in range(rounds):
        for name in RUNS:
            for py in (pythons if r % 2 == 0 else pythons[::-1]):
                env = {**base_env, compiled.ENV: "1"} if py == PURE else base_env
                done = subprocess.run([sys.executable if py == PURE else py, os.path.abspath(__file__), "--child", name,
                                       *(["--quick"] if quick else [])],
                                      capture_output=True, text=True, check=True, env=env)
                fig = json.loads(done.stdout.splitlines()[-1])
                out[name][py].append(fig["sim_s"] / fig["cpu_s"])
                ticks[name][py].append(fig["tick_us"])
    return out


#: name -> python -> the tree's tick, CPU µs, of each round (filled by :func:`real_time_factors`).
ticks: dict[str, dict[str, list[float]]] = {}


def spread_us(values: list[float]) -> str:
    return f"{statistics.median(values):.1f} µs ({min(values):.1f}–{max(values):.1f})"


def spread(values: list[float]) -> str:
    return f"{statistics.median(values):.1f}× ({min(values):.1f}–{max(values):.1f})"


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


def bench_parts(tree=MISSION, ticks: int = 6000) -> dict[str, float]:
    """Mean µs per 10 ms tick of each part of ``Simulation.step`` over the first ``ticks`` ticks.

    The parts are timed in one run and the whole step in another of the same seed (the same ticks):
    ``rest`` is what the step spends beyond the parts (the timeline, the calls between them).
    """
    def run(timed: bool) -> dict[str, float]:
        sim = Simulation(load_field(DEFAULT_FIELD), tree, rate=100.0, seed=0)
        runner, world, metrics, line, flags = sim.runner, sim.world, sim.metrics, sim.lidar, sim.flags
        clock = time.perf_counter_ns
        total = {"tree": 0, "world": 0, "line": 0, "metrics": 0, "step": 0}
        if not timed:
            a = clock()
            for _ in range(ticks):
                sim.step()
            total["step"] = clock() - a
            return {k: v / ticks / 1000 for k, v in total.items()}
        for _ in range(ticks):
            a = clock()
            runner.tick()
            b = clock()
            meas = world.advance(sim.dt, *sim.motors.output())
            c = clock()
            line.push(meas, world.sample_times)
            d = clock()
            metrics.update(world, runner.get("/module"), runner.get("/go_home/state"), flags.last)
            e = clock()
            total["tree"] += b - a
            total["world"] += c - b
            total["line"] += d - c
            total["metrics"] += e - d
        return {k: v / ticks / 1000 for k, v in total.items()}

    parts = run(True)
    parts["step"] = run(False)["step"]
    parts["rest"] = parts["step"] - parts["tree"] - parts["world"] - parts["line"] - parts["metrics"]
    return parts


def bench_recording(tree=FIELD_MISSION, ticks: int = 6000, rounds: int = 3) -> tuple[float, float]:
    """(CPU µs a step, the same writing the capture and the trace) over the first ``ticks`` ticks, default field.

    ``rowpilot sim --record CAPTURE --trace OUT``'s writing, into memory (no disk): the two runs alternate,
    ``rounds`` times each, and the medians are given."""
    import io

    plain: list[float] = []
    writing: list[float] = []
    field = load_field(DEFAULT_FIELD)
    for _ in range(rounds):
        for out, sinks in ((plain, {}), (writing, {"record": io.StringIO(), "trace": io.StringIO()})):
            sim = Simulation(field, tree, rate=100.0, seed=0, **sinks)
            start = time.thread_time_ns()
            for _ in range(ticks):
                sim.step()
            out.append((time.thread_time_ns() - start) / ticks / 1000)
            sim.close()
    return statistics.median(plain), statistics.median(writing)


def leaf_costs(duration: float = 100.0) -> tuple[float, list[tuple[str, float]]]:
    """field_mission.yaml, default field, no flags: (CPU µs a tick of the run, [(leaf class, CPU µs a tick of its updates)]).

    The leaves' figures include the clock's own cost (about 0.3 µs an update)."""
    import collections

    field = dataclasses.replace(load_field(DEFAULT_FIELD), flags=())
    sim = Simulation(field, FIELD_MISSION, rate=100.0, seed=0)
    spent: collections.Counter[str] = collections.Counter()
    clock = time.thread_time_ns  # CPU time: other jobs' preemption is not counted
    for node in sim.runner.root.iterate():
        if not node.children:
            def timed(update=node.update, name=type(node).__name__):
                t0 = clock()
                status = update()
                spent[name] += clock() - t0
                return status
            node.update = timed  # type: ignore[method-assign]
    if sim.runner.engine is not None:
        sim.runner.engine.recompile()  # the engine calls the update it found when built
    start = time.process_time()
    sim.run(duration)
    ticks = duration * sim.rate
    return (time.process_time() - start) / ticks * 1e6, [(n, ns / ticks / 1000) for n, ns in spent.most_common()]


def bench_advance(n: int = 5000) -> float:
    """us per World.advance(0.002 s): the step rowpilot sim serve takes every 2 ms in real time."""
    world = World(load_field(DEFAULT_FIELD), seed=0)
    start = time.perf_counter()
    for _ in range(n):
        world.advance(0.002, 70, 70)
    return (time.perf_counter() - start) / n * 1e6


#: The worlds' figure: plain `rowpilot sim`'s run (the default field, the field mission, the field's 800 s).
WORLD_RUN = "field_mission.yaml, default field, 800 s (plain `rowpilot sim`: the field's duration; GoHome from 150 s)"


def world_figures(rounds: int, quick: bool = False) -> None:
    """The 2D and the MuJoCo worlds side by side (the module docstring); ``quick``: 5 s runs, few ticks."""
    from rowpilot.sim.worlds import WORLDS, WorldUnavailable, require

    try:
        require("mujoco")
    except WorldUnavailable as exc:
        print(f"worlds: {exc}")
        return
    run = f"{WORLD_RUN.split(', 800 s')[0]}, first {QUICK_S:g} s (--quick: not figures)" if quick else WORLD_RUN
    print(f"the worlds side by side, {run}, simulated s per CPU s, median (min–max) of {rounds} runs "
          f"(load average {os.getloadavg()[0]:.1f}):")
    figures: dict[str, list[float]] = {w: [] for w in WORLDS}
    for r in range(rounds):
        for world in (WORLDS if r % 2 == 0 else WORLDS[::-1]):
            done = subprocess.run([sys.executable, os.path.abspath(__file__), "--child", WORLD_RUN, "--child-world", world,
                                   *(["--quick"] if quick else [])],
                                  capture_output=True, text=True, check=True)
            fig = json.loads(done.stdout.splitlines()[-1])
            figures[world].append(fig["sim_s"] / fig["cpu_s"])
    for world in WORLDS:
        target = " (target >= 20x)" if world == "mujoco" else ""
        print(f"  {world:6s} {spread(figures[world])}{target}")
    p = bench_mujoco_tick(200 if quick else 2000)
    print(f"  a MuJoCo tick (10 ms at 100 Hz, default field, cruising): physics {p['physics']:.0f} µs "
          f"({p['steps']:.0f} steps of {p['step']:.1f} µs), rays {p['rays']:.0f} µs ({p['per_ray']:.1f} µs each), "
          f"the rest of advance {p['rest']:.0f} µs; advance {p['advance']:.0f} µs")
    speed, mapped, omega, ideal = mujoco_drive_figures()
    print(f"  MuJoCo tank, flat ground: command 70 cruises at {speed:.4f} m/s (the mapping: {mapped:.4f}, "
          f"{100 * (speed / mapped - 1):+.1f}%); a pivot (70/120) turns at {omega:.3f} rad/s against "
          f"{ideal:.3f} from the track width: skid {ideal / omega:.2f} (the 2D default: 1.0)")
    for slope, heading, creep, peak in mujoco_parked_figures(2.0 if quick else 20.0):
        print(f"  MuJoCo tank parked on {slope}, heading {heading:g} deg, motors stopped: creeps {creep:.4f} mm/s "
              f"(over {2 if quick else 20} s); pivoting from rest its wheels peak at {peak:.2f}x their target speed")


def bench_mujoco_tick(ticks: int = 2000) -> dict[str, float]:
    """Mean µs of a MuJoCo World.advance(0.01) cruising down aisle 0, and of its physics steps and rays."""
    import mujoco

    from rowpilot.sim.mujoco import MujocoWorld

    world = MujocoWorld(load_field(DEFAULT_FIELD), seed=0)
    for _ in range(100):
        world.advance(0.01, 70, 70)
    clock = time.thread_time_ns
    start = clock()
    for _ in range(ticks):
        world.advance(0.01, 70, 70)
    advance = (clock() - start) / ticks / 1000
    m, d = world.model, world.data
    start = clock()
    for _ in range(ticks):
        mujoco.mj_step(m, d)
    step = (clock() - start) / ticks / 1000
    site = m.site("lidar").id
    pnt, gid = d.site_xpos[site].copy(), np.zeros(1, dtype=np.int32)
    from rowpilot.sim.mujoco.scene import RAY_GROUPS

    angles = np.radians(np.arange(360))
    vecs = np.stack([np.cos(angles), np.sin(angles), np.zeros(360)], axis=1)
    start = clock()
    for k in range(ticks):
        mujoco.mj_ray(m, d, pnt, vecs[k % 360], RAY_GROUPS, 1, -1, gid)
    per_ray = (clock() - start) / ticks / 1000
    steps = 0.01 * world.model.opt.timestep ** -1
    rays = world.lidar.rate * 0.01 * per_ray
    return {"advance": advance, "step": step, "steps": steps, "physics": steps * step, "per_ray": per_ray, "rays": rays,
            "rest": advance - steps * step - rays}


def field_from_text(text: str) -> Field:
    """A field file's text loaded as a field (through a file: load_field reads a path)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "field.yaml")
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
        return load_field(path)


def mujoco_drive_figures() -> tuple[float, float, float, float]:
    """(cruise m/s at command 70, the mapping's, pivot rad/s, the track width's) on open flat ground."""
    from rowpilot.sim.mujoco import MujocoWorld
    from rowpilot.sim.robot import tread_percent

    text = ("beds: {count: 2, width: 0.8, length: 1.0}\naisle_width: 0.9\nheadland: 12.0\n"
            "start: {x: 3.0, y: 0.0, heading: 0}\nhome: {x: -1.0, y: 0.0}\n")
    field = field_from_text(text)
    world = MujocoWorld(field, seed=0)
    for _ in range(100):
        world.advance(0.01, 70, 70)
    x0 = world.pose[0]
    for _ in range(300):
        world.advance(0.01, 70, 70)
    speed = (world.pose[0] - x0) / 3.0
    mapped = tread_percent(70, field.robot) * field.robot.tread_speed
    for _ in range(100):
        world.advance(0.01, 120, 70)
    h0 = world.tank.state.heading
    for _ in range(400):
        world.advance(0.01, 120, 70)
    omega = (world.tank.state.heading - h0) / 4.0
    return speed, mapped, omega, 2 * mapped / field.robot.track_width


def mujoco_parked_figures(seconds: float = 20.0) -> list[tuple[str, float, float, float]]:
    """(slope, heading, creep mm/s over ``seconds`` stopped after a pivot, wheel peak / target pivoting from rest)."""
    from rowpilot.sim.mujoco import MujocoWorld
    from rowpilot.sim.robot import tread_percent

    out = []
    for slope, heading in (("slope_along_deg: 6", 180.0), ("slope_along_deg: 6", -73.0), ("slope_across_deg: 6", 0.0)):
        text = ("beds: {count: 2, width: 0.8, length: 1.0}\naisle_width: 0.9\nheadland: 12.0\n"
                f"start: {{x: 3.0, y: 0.0, heading: {heading}}}\nhome: {{x: -1.0, y: 0.0}}\n"
                f"terrain: {{{slope}}}\n")
        field = field_from_text(text)
        world = MujocoWorld(field, seed=0)
        sc = world.scene
        target = tread_percent(82, field.robot) * field.robot.tread_speed / sc.wheel_radius
        peak = 0.0
        for _ in range(100):  # a pivot from rest: the servos at their torque limit
            world.advance(0.01, 82, 107)
            peak = max(peak, float(np.abs(world.data.qvel[np.concatenate([sc.left_dofs, sc.right_dofs])]).max()))
        for _ in range(100):
            world.advance(0.01, 90, 90)
        before = world.pose
        for _ in range(int(round(seconds * 100))):
            world.advance(0.01, 90, 90)
        creep = 1000 * float(np.hypot(world.pose[0] - before[0], world.pose[1] - before[1])) / seconds
        out.append((slope.split(":")[0].replace("_deg", "").replace("_", " ") + " 6 deg", heading, creep, peak / abs(target)))
    return out


def print_parts(quick: bool) -> None:
    """Where a tick goes (--parts, and in the full run): the step's parts for both trees, and the recording's cost."""
    ticks = int(QUICK_S * 100) if quick else 6000
    for tree in (MISSION, FIELD_MISSION):
        p = bench_parts(tree, ticks=ticks)
        print(f"  per 10 ms tick, {tree.name}, default field, first {ticks / 100:g} s, means: tree {p['tree']:.0f} µs, "
              f"world {p['world']:.0f} (kinematics, ~10 rays, noise), LIDAR line {p['line']:.0f}, metrics "
              f"{p['metrics']:.0f}, the rest {p['rest']:.0f}; the whole step {p['step']:.0f} µs "
              f"(load average {os.getloadavg()[0]:.1f})")
    plain_us, writing_us = bench_recording(ticks=ticks, rounds=1 if quick else 3)
    print(f"  writing the capture and the trace (--record, --trace; into memory), field_mission.yaml, first "
          f"{ticks / 100:g} s: +{writing_us - plain_us:.0f} µs a tick (the step {plain_us:.0f} → {writing_us:.0f} µs, "
          f"CPU, median of {1 if quick else 3})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=300.0, help="simulated seconds of the `rowpilot sim` process run (default 300)")
    ap.add_argument("--scans", type=int, default=5000, help="full scans to time (default 5000)")
    ap.add_argument("--rounds", type=int, default=5, help="runs of each headless figure (default 5)")
    ap.add_argument("--against", metavar="PYTHON", help="also run every headless figure with this interpreter, alternately")
    ap.add_argument("--pure", action="store_true",
                    help="also run every headless figure from the compiled modules' sources (ROWPILOT_PURE_PYTHON=1), alternately")
    ap.add_argument("--issue19", action="store_true",
                    help="only issue 19's figures: the field mission's tick and `rowpilot sim --duration 300`")
    ap.add_argument("--world", action="store_true", help="only the 2D and MuJoCo worlds side by side")
    ap.add_argument("--parts", action="store_true",
                    help="only where a tick of the field mission goes: the tree, the world, the LIDAR line, the metrics, "
                         "the capture and trace writing")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--child-world", default="2d", help=argparse.SUPPRESS)
    ap.add_argument("--quick", action="store_true", help="a smoke run in seconds (tests/benchmarks/): not figures")
    args = ap.parse_args()
    if args.quick and not args.child:
        args.duration, args.scans, args.rounds = 5.0, 20, 1
    if args.child:
        child(args.child, args.quick, args.child_world)
        return
    if args.world:
        print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
              f"numpy {np.__version__}; load average {os.getloadavg()[0]:.1f}")
        world_figures(args.rounds, args.quick)
        return
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"numpy {np.__version__}, py_trees {version('py_trees')}; load average {os.getloadavg()[0]:.1f}")
    from rowpilot import compiled

    print(f"build: {compiled.status().reason}")
    if args.parts:
        print_parts(args.quick)
        return

    pythons = [sys.executable] + ([args.against] if args.against else []) + ([PURE] if args.pure else [])
    if args.issue19:
        RUNS_ = {n: v for n, v in RUNS.items() if "`rowpilot sim --duration 300`" in n}
        RUNS.clear()
        RUNS.update(RUNS_)
    figures = real_time_factors(args.rounds, pythons, args.quick)
    print(f"headless at 100 Hz, simulated s per CPU s of Simulation.run, median (min–max) of {args.rounds} runs:")
    for name, by in figures.items():
        line = f"  {name}: {spread(by[sys.executable])}"
        for against in pythons[1:]:
            other = by[against]
            ratio = statistics.median(by[sys.executable]) / statistics.median(other)
            line += f"; {against}: {spread(other)}; ratio {ratio:.2f}"
        print(line)
        tick_line = f"      its tree tick, CPU: {spread_us(ticks[name][sys.executable])}"
        for against in pythons[1:]:
            tick_line += f"; {against}: {spread_us(ticks[name][against])}"
        print(tick_line)
    # Issue 19's second figure: `rowpilot sim --duration 300` as a user runs it, the real-time factor it reports.
    reported: dict[str, list[float]] = {p: [] for p in pythons if p != PURE}
    for r in range(args.rounds):
        for py in (list(reported) if r % 2 == 0 else list(reported)[::-1]):
            # From a folder of no checkout: `-m` puts the current folder first on sys.path.
            cli = subprocess.run([py, "-m", "rowpilot", "sim", "--duration", str(QUICK_S if args.quick else 300)],
                                 capture_output=True, text=True, check=True, cwd=tempfile.gettempdir())
            reported[py] += [float(m) for m in re.findall(r"\(([\d.]+)x real time\)", cli.stdout)]
    print("  `rowpilot sim --duration 300` (the field mission, default field), the real time it reports: "
          + "; ".join(f"{py}: {spread(v)}" for py, v in reported.items() if v))
    if args.issue19:
        return
    start = time.perf_counter()
    cli = subprocess.run([sys.executable, "-m", "rowpilot", "sim", "--tree", str(MISSION), "--duration", str(args.duration), "-q"],
                         capture_output=True, text=True)
    wall = time.perf_counter() - start
    print(f"  `rowpilot sim --tree mission.yaml` as a process (start, imports, loading included): {wall:.2f} s wall, "
          f"{args.duration / wall:.1f}x real time" + ("" if cli.returncode == 0 else f" (exit {cli.returncode})"))
    # Plain `rowpilot sim` (the README's first command's run): the field mission, the default field's duration.
    length = QUICK_S if args.quick else load_field(DEFAULT_FIELD).duration or 300.0
    walls, told = [], []
    for _ in range(args.rounds):
        start = time.perf_counter()
        cli = subprocess.run([sys.executable, "-m", "rowpilot", "sim", *(["--duration", str(QUICK_S)] if args.quick else [])],
                             capture_output=True, text=True, check=True)
        walls.append(time.perf_counter() - start)
        told += [float(m) for m in re.findall(r"\(([\d.]+)x real time\)", cli.stdout)]
    print(f"  plain `rowpilot sim` ({args.rounds} runs): the real time it reports (its run's wall time) {spread(told)}; "
          f"as a process, start and imports included, {spread([length / w for w in walls])}")
    print_parts(args.quick)
    step_us, leaves = leaf_costs(QUICK_S if args.quick else 100.0)
    print(f"  field_mission.yaml, first 100 s, no flags, each leaf's update timed: {step_us:.0f} µs a tick; "
          + ", ".join(f"{n} {us:.1f}" for n, us in leaves[:8]) + " µs")
    for name in ("default.yaml", "plants.yaml"):
        rate, rays, bad = bench_scans(name, args.scans)
        target = " (target >= 2,000)" if name == "default.yaml" else ""
        print(f"full 360-ray scans, {name}: {rate:,.0f} scans/s{target}; exact: {rays - bad} of {rays} rays "
              f"equal to the reference to the millimetre")
    print(f"World.advance(0.002 s) (rowpilot sim serve's real-time step): {bench_advance():.0f} us")
    world_figures(args.rounds, args.quick)


if __name__ == "__main__":
    main()
