"""The tree tick's CPU while the headland pivot runs, against following a row: no tick may be late.

    python benchmarks/pivot_tick.py [--duration S] [--world 2d|mujoco] [FIELD ...]

On real hardware the tree ticks at 50-100 Hz (10-20 ms a tick), and a
tick that overruns makes the next one act on stale data. The closed-loop
pivot (``PivotTo``, ``estimation/pivot.py``) lays each new scan on the
pivot's first by ICP (``estimation/scanmatch.py``) inside the tick, so the
pivot's ticks are the ones to watch. This runs the field mission
(``rowpilot sim FIELD --seed 0`` as the command runs it, 100 Hz) and times
every ``runner.tick()`` by this thread's CPU (``time.thread_time_ns``:
another job's preemption is not counted), sorted by what the tree was doing
(``/field/state`` and ``/turn/phase`` before and after the tick):

- ``pivoting``: PIVOT_OUT or PIVOT_IN, the pivot's ticks;
- ``following``: FOLLOW, a row followed;
- ``other``: the rest of the turn (crossing, entering) and the end.

It prints, per field and class, the ticks, the median, p99 and max in ms,
the ticks over 2 ms and over 5 ms, the scan match's own share of a tick
(``match work``: ``PivotControl._work``, a tick's budgeted steps of a match,
or a whole match where no budget is set) and how many scans came while a
match was still under way (not matched). The targets (the brief of issue
19's bound): the worst pivoting tick at most 2 ms at a load of about 1, no
tick over 5 ms. It asserts nothing; print the load with the figures (it
does) and re-run on a quiet machine before believing them.

Defaults: the default field and ``nav_single_plants`` (single plants: the
sparse scene the match is hardest on), 2D world, seed 0, 400 simulated s
(three headland turns on the default field).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path
from typing import Any, Callable

from rowpilot.core import keys
from rowpilot.estimation import pivot as pivot_module
from rowpilot.app.sessions.sim import Simulation
from rowpilot.sim.field import FIELDS_DIR, load_field
from rowpilot.trees import FIELD_MISSION

CLOCK = time.thread_time_ns
PIVOT_PHASES = ("PIVOT_OUT", "PIVOT_IN")


def _class(get: Callable[[str], Any]) -> str:
    state = get(keys.FIELD_STATE)
    if state == "FOLLOW":
        return "following"
    if state == "TURN" and get(keys.TURN_PHASE) in PIVOT_PHASES:
        return "pivoting"
    return "other"


def _timed(fn: Callable[..., Any], into: list[float]) -> Callable[..., Any]:
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        t0 = CLOCK()
        try:
            return fn(*args, **kwargs)
        finally:
            into.append((CLOCK() - t0) / 1e6)
    return wrapper


def run(field: str, duration: float, world: str, seed: int = 0) -> dict[str, list[float]]:
    """ms of CPU per tick by class, and per call of the scan match's work in a tick (``PivotControl._work``:
    a budgeted share, or a whole match); ``scans``: [scans observed, scans skipped] (a match under way)."""
    work: list[float] = []
    scans = [0.0, 0.0]
    Control = pivot_module.PivotControl
    saved = Control._work, Control.observe

    def observe(self: Any, points: Any, psi: float) -> Any:
        scans[0] += 1
        scans[1] += self._job is not None
        return saved[1](self, points, psi)

    Control._work = _timed(saved[0], work)  # type: ignore[method-assign]
    Control.observe = observe  # type: ignore[method-assign]
    try:
        sim = Simulation(load_field(field), FIELD_MISSION, rate=100.0, seed=seed,
                         **({} if world == "2d" else {"world": world}))
        runner, get = sim.runner, sim.runner.get
        tick = runner.tick
        out: dict[str, list[float]] = {"pivoting": [], "following": [], "other": []}

        def timed() -> None:
            before = _class(get)
            t0 = CLOCK()
            tick()
            spent = (CLOCK() - t0) / 1e6
            after = _class(get)
            # a tick that starts or ends a pivot counts as the pivot's
            kind = "pivoting" if "pivoting" in (before, after) else before
            out[kind].append(spent)

        runner.tick = timed  # type: ignore[method-assign]
        sim.run(duration, on_tick=lambda s: s.runner.get(keys.FIELD_STATE) == "END")
        sim.close()
    finally:
        Control._work, Control.observe = saved  # type: ignore[method-assign]
    out["match work"] = work
    out["scans"] = scans
    return out


def _p(xs: list[float], q: float) -> float:
    s = sorted(xs)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


def table(name: str, figures: dict[str, list[float]]) -> str:
    lines = [f"{name}", f"  {'':12} {'n':>7} {'median':>8} {'p99':>8} {'max':>8} {'>2ms':>6} {'>5ms':>6}   (ms of CPU)"]
    for kind, xs in figures.items():
        if kind == "scans":
            lines.append(f"  scans observed while pivoting {xs[0]:.0f}, not matched (a match under way) {xs[1]:.0f}")
            continue
        if not xs:
            lines.append(f"  {kind:12} {0:>7}")
            continue
        lines.append(f"  {kind:12} {len(xs):>7} {statistics.median(xs):8.3f} {_p(xs, 0.99):8.3f} {max(xs):8.3f} "
                     f"{sum(x > 2 for x in xs):>6} {sum(x > 5 for x in xs):>6}")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("fields", nargs="*")
    ap.add_argument("--duration", type=float, default=400.0, help="simulated s a field (default 400; stops at END)")
    ap.add_argument("--world", default="2d", choices=("2d", "mujoco"))
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    fields = args.fields or [str(FIELDS_DIR / "default.yaml"), str(FIELDS_DIR / "variants/nav_single_plants.yaml")]
    print(f"# {platform.node()} {platform.processor() or platform.machine()}, python {platform.python_version()}, "
          f"load average {os.getloadavg()[0]:.2f} at the start, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    for f in fields:
        figures = run(f, args.duration, args.world, args.seed)
        print(table(f"{Path(f).stem} ({args.world}, seed {args.seed}, {args.duration:g} s)", figures))
    print(f"# load average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
