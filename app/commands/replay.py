"""``rowpilot replay CAPTURE [--tree TREE] [--trace OUT] [--render]``: a tree over a capture, no hardware.

The tree is the one the capture names (its first line's ``tree``, written by
``run --record`` and ``sim --record``): replay says so, and warns when that
file changed since the recording (its digest differs). A capture that names
none (the conformance captures, the original's) replays with
``trees/mission.yaml``; ``--tree`` chooses any other.

A regular file is checked whole before the first tick (a bad line is an
error before any trace is written); a pipe, a FIFO or standard input (``-``)
is read once, each line checked as it comes: a bad line stops the replay
with its ``file:line:col`` error after the ticks before it.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Callable

from rowpilot.core import keys
from rowpilot.core.capture import CapturePlayer, CaptureReader, Provenance
from rowpilot.app.commands import UsageError
from rowpilot.app.loggers import attach as transition_log
from rowpilot.app.testing import coverage
from rowpilot.app.monitor import attach as monitor
from rowpilot.engine import DEFAULT_ENGINE, ENGINES
from rowpilot.app.runner import Runner
from rowpilot.app.trace_line import TraceEncoder
from rowpilot.trees import MISSION, LoadedTree, load_tree


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "replay",
        help="run a tree over a recorded capture and write its trace",
        description="Run a tree over a capture (JSON Lines, tests/data/spec/replay-format.md): no hardware, "
                    "the same decisions the recorded run made.",
        epilog="examples:\n  rowpilot replay run.capture.jsonl --trace run.trace.jsonl\n"
               "  rowpilot replay run.capture.jsonl --render --from 50 --to 60 --changed",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("capture", type=Path, help="capture (JSON Lines, replay-format.md): a file, a FIFO, or - for standard input")
    p.add_argument("--tree", type=Path, help="tree file (default: the --scenario's tree, else the tree the capture names, "
                                             "else the shipped mission.yaml)")
    p.add_argument("--scenario", type=Path, metavar="FILE",
                   help="a scenario file (rowpilot test): its tree, with its stand-ins and initial values")
    p.add_argument("--trace", type=Path, help="write the trace here ('-' for standard output)")
    p.add_argument("--render", action="store_true",
                   help="after each tick print the tree (the nodes it visited, with their statuses) and the keys that changed")
    p.add_argument("--from", dest="render_from", type=float, metavar="T", help="with --render: from T s on the capture's clock")
    p.add_argument("--to", dest="render_to", type=float, metavar="T", help="with --render: up to T s")
    p.add_argument("--every", type=int, default=1, metavar="N", help="with --render: every Nth tick of the window")
    p.add_argument("--changed", action="store_true",
                   help="with --render: only ticks in which a node's status, a state or a command changed")
    p.add_argument("--full", action="store_true", help="with --render: draw every node, not only the visited ones")
    p.add_argument("--speed", type=float, metavar="X",
                   help="replay at X times the capture's pace (default: as fast as possible; 1 with --web or --groot)")
    p.add_argument("--engine", choices=ENGINES, default=DEFAULT_ENGINE,
                   help="tick path: rowpilot's compiled engine (default) or stock py_trees ticking")
    monitor.add_arguments(p)
    transition_log.add_arguments(p)
    coverage.add_arguments(p)
    p.set_defaults(func=run)


def replay(capture: Path, tree: Path | LoadedTree | None = None, render: bool = False, out=None, render_out=None,
           args=None, warn=None, engine: str = DEFAULT_ENGINE,
           prepare: Callable[[Runner, CapturePlayer], None] | None = None) -> Runner:
    """Run ``tree`` over ``capture``; write trace lines to ``out`` and renders to ``render_out``.

    ``tree`` None: the tree the capture names (said on ``warn``), else
    mission.yaml. ``prepare`` is called with the runner and the player once
    the tree is set up, before the first tick (a scenario's checks, coverage,
    transition logs attach there).

    A regular file is read twice, a line at a time (memory stays flat with its
    length): once to check every line, so a bad one is a CaptureError before
    any trace is written, then to replay. A stream is read once
    (:attr:`CaptureReader.streamed`). A torn last line is reported once to
    ``warn`` (standard error) and the ticks before it are replayed.
    """
    warn = warn or sys.stderr
    reader = CaptureReader(capture)
    streamed = reader.streamed
    reloads: list[tuple[int, Provenance]] = []
    if not streamed:
        reader.check()
        if reader.torn is not None:
            print(reader.torn, file=warn)
        reloads = reader.reloads
    player = CapturePlayer(reader)  # reads the first line: the tree it names, if any
    chosen = _choose_tree(tree, reader.provenance, reader.name, warn)
    _warn_of_reloads(reloads, warn)
    runner = Runner(chosen, {**player.bindings(), "motors": _Discard()}, render=render, engine=engine)
    if prepare is not None:
        prepare(runner, player)
    monitors = None

    def capture_clock() -> float:
        tick = player.current
        return tick.clock if tick.clock is not None else (tick.t or 0.0)

    speed = getattr(args, "speed", None)
    if args is not None and monitor.wanted(args):
        monitors = monitor.Monitors(args, runner, clock=capture_clock)
        speed = 1.0 if speed is None else speed
    if speed:
        runner.after_tick.append(monitor.Pacer(capture_clock, speed))
    elif not streamed:
        player.read_ahead = 64  # as fast as it goes: read a batch of lines, then tick them
    try:
        # A stream is ticked as its lines come, and each tick's trace line goes out at once.
        _play(player, runner, render, out, render_out, _window(args), flush=streamed)
    finally:
        if monitors is not None:
            monitors.close()
    if streamed:
        if reader.torn is not None:
            print(reader.torn, file=warn)
        _warn_of_reloads(reader.reloads, warn)
    return runner


def _choose_tree(tree: Path | LoadedTree | None, made: Provenance | None, name: str, warn: Any) -> Any:
    """The tree to replay with: the one given, else the one the capture names (checked), else mission.yaml."""
    from rowpilot.app.provenance import load_recorded, recorded_base
    from rowpilot.core.yamlfile import FileError

    if isinstance(tree, LoadedTree):  # a scenario's tree, built with its stand-ins: what the user asked for
        return tree
    if tree is not None:
        if made is not None and Path(tree).resolve() != Path(made.tree):
            print(f"replay: the capture was recorded with {made.tree}; replaying with {tree}, as asked", file=warn)
        base = recorded_base(made, name)
        if base is None:
            return tree
        # The capture's robot (its geometry, as the simulator told the mission): the leaves are built
        # for it, as in the run, whichever tree replays it.
        try:
            return load_tree(tree, robot_base=base)
        except FileError as exc:
            raise UsageError(str(exc)) from None
    if made is None:
        return MISSION  # the original's captures name no tree: they are mission.yaml's
    if not Path(made.tree).exists():
        raise UsageError(f"{name}: recorded with the tree {made.tree}, which is not here; give --tree TREE")
    try:
        loaded, now = load_recorded(made.tree, robot_base=recorded_base(made, name))
    except FileError as exc:
        raise UsageError(f"{name}: recorded with the tree {made.tree}, which no longer loads: {exc}") from None
    print(f"replay: with the tree the capture was recorded with, {made.tree} (rowpilot {made.rowpilot})", file=warn)
    if now.sha256 != made.sha256:
        print(f"replay: warning: {made.tree} has changed since the recording (its files' digest was "
              f"{made.sha256[:12]}, is {now.sha256[:12]}): the trace may differ from the run's", file=warn)
    return loaded


def _warn_of_reloads(reloads: list[tuple[int, Provenance]], warn: Any) -> None:
    for index, made in reloads[:3]:
        print(f"replay: warning: the tree was reloaded during the recording, at tick {index} ({made.tree}, digest "
              f"{made.sha256[:12]}); this replay ticks one tree throughout", file=warn)
    if len(reloads) > 3:
        print(f"replay: ... and {len(reloads) - 3} more reloads", file=warn)


@dataclass
class RenderWindow:
    """Which ticks ``--render`` prints: a clock window, every Nth, only those where something changed."""

    start: float | None = None
    end: float | None = None
    every: int = 1
    changed_only: bool = False
    full: bool = False
    _seen: int = 0
    _statuses: tuple = ()

    def wants(self, runner: Runner, clock: float) -> bool:
        if (self.start is not None and clock < self.start) or (self.end is not None and clock > self.end):
            return False
        self._seen += 1
        if (self._seen - 1) % self.every:
            return False
        if not self.changed_only:
            return True
        statuses = tuple(n.status for n in runner.root.iterate())
        moved, self._statuses = statuses != self._statuses, statuses
        # A key that changes nearly every tick (declared noisy: the scan, the goals, the pose) is not news.
        noisy = runner.loaded.mission_keys().noisy
        return moved or any(k not in noisy for k in runner.changed())


_DERIVED = frozenset({keys.TREE_FAILED})


def _play(player: CapturePlayer, runner: Runner, render: bool, out, render_out, window: RenderWindow | None = None,
          flush: bool = False) -> None:
    window = window or RenderWindow()
    trace_line = TraceEncoder()  # json.dumps(runner.trace()), byte for byte
    for tick in player:
        # Run-time faults are inputs; /faults/tree_failed is the tree's outcome, derived again here.
        faults = tick.faults - _DERIVED if tick.faults else tick.faults
        for key in faults:
            runner.set_fault(key, True)
        if tick.resolved:  # the operator's "resolved", pressed before this tick, is an input like the flags
            runner.resolve_help()
        runner.tick()
        if out is not None:
            out.write(trace_line(runner) + "\n")
            if flush:
                out.flush()
        if render and render_out is not None:
            clock = tick.clock if tick.clock is not None else tick.t
            if window.wants(runner, clock if clock is not None else float(runner.count - 1)):
                render_out.write(runner.render(clock, collapse=not window.full) + "\n")
        for key in faults:
            runner.set_fault(key, False)


def _window(args: argparse.Namespace | None) -> RenderWindow:
    if args is None:
        return RenderWindow()
    if getattr(args, "every", 1) < 1:
        raise UsageError("--every must be 1 or more")
    return RenderWindow(getattr(args, "render_from", None), getattr(args, "render_to", None), getattr(args, "every", 1),
                        getattr(args, "changed", False), getattr(args, "full", False))


class _Discard:
    """The MotorSink of a replay: the trace holds the commands, so nothing is kept (memory stays flat)."""

    def command(self, left: int, right: int) -> None:
        pass

    def stop(self) -> None:
        pass


class _TraceFile:
    """The ``--trace`` file, opened at the first line: a capture or tree that is refused leaves no
    empty trace behind (nor truncates the one an earlier replay wrote)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.file: IO[str] | None = None

    def write(self, text: str) -> int:
        if self.file is None:
            self.file = open(self.path, "w", encoding="utf-8")
        return self.file.write(text)

    def finish(self) -> None:
        """After a replay that ran: the file exists even when the capture had no tick."""
        if self.file is None:
            self.file = open(self.path, "w", encoding="utf-8")

    def flush(self) -> None:
        if self.file is not None:
            self.file.flush()

    def close(self) -> None:
        if self.file is not None:
            self.file.close()


def _tree(args: argparse.Namespace) -> Path | LoadedTree | None:
    """``--tree``, or the ``--scenario``'s tree with its stand-ins and initial values; None: the capture's (replay())."""
    if args.scenario is None:
        return args.tree
    if args.tree is not None:
        raise UsageError("--scenario names its tree; give --tree or --scenario, not both")
    from rowpilot.app.testing.scenario import load_scenario

    _, loaded = load_scenario(args.scenario)
    return loaded


def run(args: argparse.Namespace) -> int:
    out: IO[str] | _TraceFile | None = None
    tree = _tree(args)
    attached: dict[str, object] = {}

    def prepare(runner: Runner, player: CapturePlayer) -> None:
        if coverage.wanted(args):
            attached["coverage"] = coverage.attach(runner, runner.loaded)

        def clock() -> float:  # the capture's clock, else its t, else 10 ms a tick
            tick = player.current
            return tick.clock if tick.clock is not None else tick.t if tick.t is not None else player.index * 0.01

        attached["logs"] = transition_log.attach(args, runner, clock)

    if args.trace is not None:
        out = sys.stdout if str(args.trace) == "-" else _TraceFile(args.trace)
    try:
        runner = replay(args.capture, tree, args.render, out, sys.stdout, args, engine=args.engine, prepare=prepare)
        if isinstance(out, _TraceFile):
            out.finish()
    finally:
        if isinstance(out, _TraceFile):
            out.close()
        logs = attached.get("logs")
        if logs is not None:
            logs.close()  # type: ignore[attr-defined]
    lidar = runner.get("/lidar/accepted"), runner.get("/lidar/dropped"), runner.get("/lidar/bytes_dropped")
    print(
        f"replayed {runner.count} ticks: {lidar[0]} packets accepted, {lidar[1]} frames and "
        f"{lidar[2]} bytes dropped; rows picked {runner.get('/rows_picked')}",
        file=sys.stderr,
    )
    visitor = attached.get("coverage")
    if visitor is not None:
        counts = coverage.Coverage()
        counts.add_run(runner.loaded.files[0], visitor, runner.root)  # type: ignore[arg-type]
        return coverage.finish(args, counts, sys.stderr)
    return 0
