"""``rowpilot replay CAPTURE [--tree TREE] [--trace OUT] [--render]``: a tree over a capture, no hardware."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from rowpilot.behaviours.io import RecordingSink
from rowpilot.capture import CaptureError, CapturePlayer, read_capture
from rowpilot.commands import UsageError
from rowpilot.monitor import attach as monitor
from rowpilot.engine import DEFAULT_ENGINE, ENGINES
from rowpilot.runner import Runner
from rowpilot.trees import MISSION


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="run a tree over a recorded capture and write its trace")
    p.add_argument("capture", type=Path, help="capture file (JSON Lines, replay-format.md)")
    p.add_argument("--tree", type=Path, default=MISSION, help="tree file (default: the shipped mission.yaml)")
    p.add_argument("--trace", type=Path, help="write the trace here ('-' for standard output)")
    p.add_argument("--render", action="store_true", help="after each tick print the tree's statuses and changed keys")
    p.add_argument("--speed", type=float, metavar="X",
                   help="replay at X times the capture's pace (default: as fast as possible; 1 with --web or --groot)")
    p.add_argument("--engine", choices=ENGINES, default=DEFAULT_ENGINE,
                   help="tick path: rowpilot's compiled engine (default) or stock py_trees ticking")
    monitor.add_arguments(p)
    p.set_defaults(func=run)


def replay(capture: Path, tree: Path, render: bool = False, out=None, render_out=None, args=None,
           engine: str = DEFAULT_ENGINE) -> Runner:
    """Run ``tree`` over ``capture``; write trace lines to ``out`` and renders to ``render_out``."""
    try:
        ticks = read_capture(capture)
    except CaptureError as exc:
        raise UsageError(str(exc)) from None
    player = CapturePlayer(ticks)
    runner = Runner(tree, {**player.bindings(), "motors": RecordingSink()}, render=render, engine=engine)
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
    try:
        _play(player, runner, render, out, render_out)
    finally:
        if monitors is not None:
            monitors.close()
    return runner


def _play(player: CapturePlayer, runner: Runner, render: bool, out, render_out) -> None:
    for tick in player:
        for key in tick.faults:
            runner.set_fault(key, True)
        runner.tick()
        if out is not None:
            out.write(json.dumps(runner.trace()) + "\n")
        if render and render_out is not None:
            render_out.write(runner.render() + "\n")
        for key in tick.faults:
            runner.set_fault(key, False)


def run(args: argparse.Namespace) -> int:
    out = None
    if args.trace is not None:
        out = sys.stdout if str(args.trace) == "-" else open(args.trace, "w", encoding="utf-8")
    try:
        runner = replay(args.capture, args.tree, args.render, out, sys.stdout, args, engine=args.engine)
    finally:
        if out is not None and out is not sys.stdout:
            out.close()
    lidar = runner.get("/lidar/accepted"), runner.get("/lidar/dropped"), runner.get("/lidar/bytes_dropped")
    print(
        f"replayed {runner.count} ticks: {lidar[0]} packets accepted, {lidar[1]} frames and "
        f"{lidar[2]} bytes dropped; rows picked {runner.get('/rows_picked')}",
        file=sys.stderr,
    )
    return 0
