"""Run one scenario: its tree (stand-ins in place) in its world, every expectation checked after every tick.

A simulated world runs as ``rowpilot sim`` runs it (lockstep, seeded: the
same scenario gives the same run); a capture is replayed as ``rowpilot
replay`` replays it. The checks read what each tick left: the blackboard,
the flags the tree read, and in a simulation the world as the tree saw it
(the pose at the tick, collisions up to it). At the end the ``at_end``
expectations read the run's metrics too.

The :class:`Outcome` is plain data, so it can come back from another
process or a Dask worker.
"""

from __future__ import annotations

import dataclasses
import math
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import py_trees

from rowpilot.app.testing import coverage as cov
from rowpilot.app.testing.expect import DEADBAND, Expectation, Observation
from rowpilot.app.testing.scenario import DEFAULT_DURATION, Scenario, load_scenario
from rowpilot.core import keys
from rowpilot.trees import LoadedTree

_STORAGE = py_trees.blackboard.Blackboard.storage


@dataclass
class Broke:
    """One expectation that broke: which, where it is written, the tick, and what was seen."""

    index: int
    text: str
    line: int
    col: int
    tick: int
    t: float
    message: str
    values: list[str]


@dataclass
class Outcome:
    """What running a scenario gave; ``passed`` when it ran and no expectation broke."""

    path: str
    name: str
    tree: str
    simulated: bool
    capture: str | None
    broken: list[Broke] = field(default_factory=list)
    error: str | None = None
    ticks: int = 0
    seconds: float = 0.0  # simulated (or capture) seconds run
    wall: float = 0.0
    coverage: dict[str, Any] | None = None
    slow: bool = False

    @property
    def passed(self) -> bool:
        return self.error is None and not self.broken

    @property
    def first(self) -> Broke | None:
        return min(self.broken, key=lambda b: (b.tick, b.index)) if self.broken else None


class Checker:
    """Feeds each tick's observation to the expectations, keeping the flags of the tick before."""

    def __init__(self, expectations: tuple[Expectation, ...], rate: float, deadband: tuple[float, float]) -> None:
        self.expectations = expectations
        self.rate = rate
        self.deadband = deadband
        self.previous: frozenset[str] = frozenset()
        self.last: Observation | None = None
        for e in expectations:
            e.start(rate)

    def tick(self, tick: int, t: float, flags: frozenset[str], live: Any = None, new_collisions: list | None = None) -> None:
        obs = Observation(tick, t, _STORAGE, flags, self.previous, live, new_collisions or [], None, self.deadband)
        for e in self.expectations:
            e.on_tick(obs)
        self.previous = flags
        self.last = obs

    def finish(self, metrics: dict[str, Any]) -> list[Broke]:
        last = self.last
        obs = Observation(last.tick if last else 0, last.t if last else 0.0, _STORAGE,
                          last.flags if last else frozenset(), last.previous_flags if last else frozenset(),
                          last.live if last else None, [], metrics, self.deadband)
        out = []
        for e in self.expectations:
            e.finish(obs)
            if e.broken is not None:
                b = e.broken
                out.append(Broke(e.index, e.text, e.where.line, e.where.col, b.tick, b.t, b.message, b.values))
        return out


def _live(sim: Any) -> Any:
    """The world values a condition may read, as the tree saw them at this tick."""
    world, field_, metrics = sim.world, sim.field, sim.metrics

    def live(name: str) -> Any:
        st = world.tank.state
        if name == "x":
            return round(st.x, 4)
        if name == "y":
            return round(st.y, 4)
        if name == "heading":
            return round(math.degrees(math.remainder(st.heading, math.tau)), 2)
        if name == "region":
            return metrics.region
        if name == "aisle":
            return int(metrics.region.split()[1]) if metrics.region.startswith("aisle") else None
        if name == "collisions":
            return len(world.collisions)
        if name == "distance_to_home":
            return round(math.hypot(st.x - field_.home[0], st.y - field_.home[1]), 4)
        raise KeyError(name)

    return live


def run_loaded(sc: Scenario, loaded: LoadedTree, coverage: cov.Coverage | None = None,
               record: Path | None = None) -> Outcome:
    """Run a scenario already read (its tree built, stand-ins in place); ``record`` writes a capture of a simulation."""
    out = Outcome(str(sc.path), sc.name, str(sc.tree), sc.simulated, str(sc.capture) if sc.capture else None, slow=sc.slow)
    start = time.perf_counter()
    try:
        if sc.simulated:
            metrics, visitor, root = _simulate(sc, loaded, out, record, coverage is not None)
        else:
            metrics, visitor, root = _replay(sc, loaded, out, coverage is not None)
        out.broken = metrics.pop("_broken")
        if coverage is not None and visitor is not None:
            coverage.add_run(sc.tree, visitor, root)
    except Exception as exc:  # noqa: BLE001 - a scenario that cannot run is a failed scenario, said in one line
        last = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
        where = f" ({Path(last.filename).name}:{last.lineno})" if last else ""
        from rowpilot.app.errors import UsageError
        from rowpilot.core.yamlfile import FileError

        out.error = str(exc) if isinstance(exc, (UsageError, FileError)) else f"{type(exc).__name__}: {exc}{where}"
    out.wall = time.perf_counter() - start
    return out


def _simulate(sc: Scenario, loaded: LoadedTree, out: Outcome, record: Path | None,
              with_coverage: bool) -> tuple[dict[str, Any], Any, Any]:
    from rowpilot.app.sessions.sim import Simulation
    from rowpilot.core.capture import LineFile
    from rowpilot.sim.field import load_field

    field_ = load_field(sc.field)
    if sc.flags is not None:
        field_ = dataclasses.replace(field_, flags=sc.flags)
    duration = sc.duration or field_.duration or DEFAULT_DURATION
    rec = LineFile(record) if record is not None else None
    try:
        sim = Simulation(field_, loaded, rate=sc.rate, seed=sc.seed, record=rec)
        checker = Checker(sc.expectations, sc.rate, field_.robot.deadband or DEADBAND)
        visitor = cov.attach(sim.runner, loaded) if with_coverage else None
        live = _live(sim)
        world, flags = sim.world, sim.flags
        seen = [0]

        def observe(runner: Any) -> None:
            n = len(world.collisions)
            new = world.collisions[seen[0]:n] if n != seen[0] else None
            seen[0] = n
            checker.tick(runner.count - 1, world.time, flags.last, live, new)

        sim.runner.after_tick.append(observe)
        try:
            result = sim.run(duration)
        finally:
            sim.close()
        out.ticks = sim.runner.count
        out.seconds = result["sim_time"]
        result["_broken"] = checker.finish(result)
        return result, visitor, sim.runner.root
    finally:
        if rec is not None:
            rec.close()


def _replay(sc: Scenario, loaded: LoadedTree, out: Outcome, with_coverage: bool) -> tuple[dict[str, Any], Any, Any]:
    from rowpilot.app.commands.replay import replay

    assert sc.capture is not None
    checker = Checker(sc.expectations, sc.rate, DEADBAND)
    state: dict[str, Any] = {}

    def prepare(runner: Any, player: Any) -> None:
        if with_coverage:
            state["visitor"] = cov.attach(runner, loaded)

        def observe(r: Any) -> None:
            tick = player.current
            t = tick.clock if tick.clock is not None else (tick.t if tick.t is not None else (r.count - 1) / sc.rate)
            if sc.duration is not None and t > sc.duration + 1e-9:
                return
            checker.tick(r.count - 1, t, tick.flags)

        runner.after_tick.append(observe)

    runner = replay(sc.capture, loaded, prepare=prepare)
    runner.shutdown()
    last = checker.last
    out.ticks = runner.count
    out.seconds = last.t if last else 0.0
    metrics = {"ticks": runner.count, "sim_time": out.seconds}
    metrics["_broken"] = checker.finish(metrics)
    return metrics, state.get("visitor"), runner.root


def run_scenario(path: str | Path, coverage: cov.Coverage | None = None, record: Path | None = None) -> Outcome:
    """Read and run a scenario file (FileError if it cannot be read)."""
    sc, loaded = load_scenario(path)
    return run_loaded(sc, loaded, coverage, record)


def run_for_pool(path: str, with_coverage: bool, record: str | None) -> Outcome:
    """A worker's run (another process, or a Dask worker): the outcome with its coverage as data."""
    from rowpilot.core.yamlfile import FileError

    c = cov.Coverage() if with_coverage else None
    try:
        out = run_scenario(path, c, Path(record) if record else None)
    except FileError as exc:
        return Outcome(path, "", "", True, None, error=str(exc))
    if c is not None:
        out.coverage = c.to_data()
    return out


__all__ = ["Outcome", "Broke", "run_scenario", "run_loaded", "run_for_pool", "Checker"]
