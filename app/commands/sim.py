"""``rowpilot sim [FIELD] [--tree TREE] [--duration S] [--rate HZ] [--seed N] ...``: a tree drives the simulated robot.

Lockstep and deterministic for a seed: the same field, tree, rate and seed
give the same run, the same trace and the same capture. ``--record`` writes
a capture that ``rowpilot replay CAPTURE --trace OUT`` turns into exactly
this run's ``--trace``.

``rowpilot sim NAME ...`` runs a sub-command instead when NAME is one of
:data:`SUBCOMMANDS` (``serve``: the simulated robot as serial devices).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Any

from rowpilot.app.commands import UsageError
from rowpilot.app.flag_schedule import flag_window
from rowpilot.app.help_calls import add_on_help_argument
from rowpilot.app.loggers import attach as transition_log
from rowpilot.app.testing import coverage
from rowpilot.app.sessions.field_robot import describe_base, mismatches, robot_base
from rowpilot.app.monitor import attach as monitor
from rowpilot.engine import DEFAULT_ENGINE, ENGINES

#: Sub-commands of ``rowpilot sim``: name -> (module, function, one-line help).
#: The module is imported only when its name is given; the function takes the
#: subparsers action of ``rowpilot sim`` and adds the sub-command's parser
#: (setting ``func``), as the top-level commands' ``register`` functions do.
SUBCOMMANDS: dict[str, tuple[str, str, str]] = {
    "serve": ("rowpilot.app.commands.sim_serve", "register_serve",
              "expose the simulated robot as serial devices on pseudo-terminals"),
}


class _SimParser(argparse.ArgumentParser):
    """``rowpilot sim``'s parser: a first argument naming a sub-command hands the rest to it."""

    def parse_known_args(self, args=None, namespace=None):  # type: ignore[override]
        if args and args[0] in SUBCOMMANDS:
            return _subcommand_parser(self.prog, args[0]).parse_known_args(args, namespace)
        return super().parse_known_args(args, namespace)


def _subcommand_parser(prog: str, name: str) -> argparse.ArgumentParser:
    """A parser for ``rowpilot sim NAME ...`` holding just that sub-command."""
    module, function, help_ = SUBCOMMANDS[name]
    holder = argparse.ArgumentParser(prog=prog)
    sub = holder.add_subparsers(dest="sim_command", metavar="COMMAND")
    try:
        mod = __import__(module, fromlist=[function])
    except ImportError as exc:
        if exc.name != module:
            raise
        sub.add_parser(name, help=help_).set_defaults(func=lambda args: _missing(name))
        return holder
    getattr(mod, function)(sub)
    return holder


def _missing(name: str) -> int:
    raise UsageError(f"'rowpilot sim {name}' is not available in this installation")


def register(sub: argparse._SubParsersAction) -> None:
    epilog = ("examples:\n  rowpilot sim\n  rowpilot sim sim/fields/plants.yaml --tree trees/mission.yaml --live\n"
              "  rowpilot sim --flag basketFull@20 --metrics - --quiet\n\nsub-commands:\n"
              + "\n".join(f"  rowpilot sim {n} ...  {h}" for n, (_, _, h) in SUBCOMMANDS.items()))
    p = sub.add_parser(
        "sim",
        help="drive the simulated robot through a strawberry field with a tree",
        description="Run a tree against the simulated robot in a field, lockstep, and report what it did.",
        epilog=epilog,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.__class__ = _SimParser
    p.add_argument("field", type=Path, nargs="?", metavar="FIELD",
                   help="field file (default: the packaged sim/fields/default.yaml)")
    p.add_argument("--tree", type=Path, help="tree file (default: the field mission, trees/field_mission.yaml; trees/mission.yaml is the original)")
    p.add_argument("--duration", type=float, metavar="S",
                   help="simulated seconds (default: the field's 'duration', else 300)")
    p.add_argument("--rate", type=float, default=100.0, metavar="HZ", help="control ticks per simulated second (default 100)")
    p.add_argument("--seed", type=int, default=0, metavar="N", help="seed of the sensor noise (default 0)")
    p.add_argument("--flag", action="append", metavar="NAME@FROM[-TO]", dest="flags",
                   help="raise flag NAME from FROM s (to TO s); repeatable; replaces the field's flag schedule")
    p.add_argument("--live", action="store_true", help="redraw the run in the terminal, in place")
    p.add_argument("--speed", type=float, default=1.0, metavar="X",
                   help="with --live, --web or --groot: simulated seconds per wall second (0 = as fast as possible; default 1)")
    p.add_argument("--record", type=Path, metavar="CAPTURE", help="write a capture for 'rowpilot replay'")
    p.add_argument("--trace", type=Path, metavar="OUT", help="write the trace ('-' for standard output)")
    p.add_argument("--plot", type=Path, metavar="PNG", help="draw field, trajectory, collisions and turns (needs matplotlib)")
    p.add_argument("--metrics", type=Path, metavar="JSON", help="write the metrics as JSON ('-' for standard output)")
    p.add_argument("--quiet", "-q", action="store_true", help="no summary")
    p.add_argument("--engine", choices=ENGINES, default=DEFAULT_ENGINE,
                   help="tick path: rowpilot's compiled engine (default) or stock py_trees ticking")
    p.add_argument("--operator", type=float, metavar="SECONDS",
                   help="a simulated operator answers each call for help after SECONDS of simulated time: takes away "
                        "the obstacle nearest the robot's path, or puts the robot back in its aisle, then presses 'resolved'")
    p.add_argument("--until-done", action="store_true",
                   help="end the run early once every aisle is completed and the robot has stood still for 10 s")
    add_on_help_argument(p)
    add_world_argument(p)
    monitor.add_arguments(p)
    monitor.add_watch_argument(p)
    transition_log.add_arguments(p)
    coverage.add_arguments(p)
    p.set_defaults(func=run)


def add_world_argument(p: argparse.ArgumentParser) -> None:
    """``--world 2d|mujoco`` (``rowpilot sim`` and ``rowpilot sim serve``)."""
    from rowpilot.sim.worlds import DEFAULT_WORLD, WORLDS

    p.add_argument("--world", choices=WORLDS, default=DEFAULT_WORLD,
                   help="the simulator: the 2D world (default) or MuJoCo's contact dynamics, terrain and 3D scan "
                        "(the 'mujoco' extra; docs/mujoco.md)")


def require_world(name: str) -> None:
    """A world whose extra is missing is one line saying how to install it (exit 2)."""
    from rowpilot.sim.worlds import WorldUnavailable, require

    try:
        require(name)
    except WorldUnavailable as exc:
        raise UsageError(str(exc)) from None


def _looks_like_tree(path: Path) -> bool:
    """A tree file has a top-level ``tree:`` and no ``beds:`` (read as text: a broken file is load_field's to report)."""
    import re

    try:
        if not path.is_file():  # a FIFO would wait for a writer, a device never ends
            return False
        with open(path, "rb") as fh:  # the start is enough: the file may be huge
            text = fh.read(1 << 20).decode("utf-8", errors="replace")
    except OSError:
        return False
    return bool(re.search(r"^tree\s*:", text, re.M)) and not re.search(r"^beds\s*:", text, re.M)


def run(args: argparse.Namespace) -> int:
    """``rowpilot sim``: SIGINT and SIGTERM end it alike (exit 130, 143), files closed on a whole line."""
    from rowpilot.app.commands.signals import StopSignals, Terminated

    with StopSignals():  # the first signal raises; repeats are ignored while the files close
        try:
            return _run(args)
        except (KeyboardInterrupt, Terminated) as exc:
            what = "interrupted" if isinstance(exc, KeyboardInterrupt) else "terminated"
            print(f"rowpilot sim: {what}; the capture and trace written so far end on a whole tick", file=sys.stderr)
            return StopSignals.exit_code(exc)


def _run(args: argparse.Namespace) -> int:
    from rowpilot.app.commands.signals import StopSignals, Terminated
    from rowpilot.core.capture import LineFile
    from rowpilot.sim.field import DEFAULT_FIELD, load_field
    from rowpilot.sim.metrics import summary_text
    from rowpilot.app.help_calls import OnHelpCommand
    from rowpilot.app.sessions.sim import Simulation
    from rowpilot.app.provenance import load_recorded
    from rowpilot.trees import FIELD_MISSION

    if args.rate <= 0:
        raise UsageError("--rate must be above 0")
    require_world(args.world)
    if args.duration is not None and args.duration <= 0:
        raise UsageError("--duration must be above 0")
    if args.operator is not None and args.operator < 0:
        raise UsageError("--operator SECONDS must be 0 or more")
    if args.operator is not None and args.world != "2d":
        # (the operator takes an obstacle away or puts the robot back: only the 2D world can, so far)
        raise UsageError(f"--operator works in the 2D world only, not --world {args.world}")
    if args.plot is not None:
        from rowpilot.sim.plot import PlotUnavailable, require

        try:
            require()
        except PlotUnavailable as exc:
            raise UsageError(str(exc)) from None
    field_path = args.field or DEFAULT_FIELD
    if args.field is not None and args.field.suffix in (".yaml", ".yml") and args.field.is_file() and _looks_like_tree(args.field):
        raise UsageError(f"{args.field} is a tree file, not a field: did you mean --tree {args.field}?")
    field = load_field(field_path)
    if args.flags:
        field = dataclasses.replace(field, flags=tuple(flag_window(spec) for spec in args.flags))
    tree_path = args.tree or FIELD_MISSION
    # The mission's robot model on the field's geometry (footprint, LIDAR mount), as a robot file would say it
    base = robot_base(field)
    tree, made = load_recorded(tree_path, robot_base=base)  # and which tree it is, for the capture
    duration = args.duration or field.duration or 300.0
    stdout_taken = "-" in (str(args.trace), str(args.metrics))
    report = sys.stderr if stdout_taken or args.live else sys.stdout

    files: list[Any] = []

    def open_out(path: Path | None):
        if path is None:
            return None
        if str(path) == "-":
            return sys.stdout
        try:
            fh = LineFile(path)  # whole lines, flushed every 100 ms of wall time: a SIGKILL loses at most that
        except OSError as exc:
            raise UsageError(f"{path}: cannot write: {exc.strerror}") from None
        files.append(fh)
        return fh

    try:
        record = open_out(args.record)
        trace = open_out(args.trace)
        sim = Simulation(field, tree, rate=args.rate, seed=args.seed, record=record, trace=trace, render=args.live,
                         engine=args.engine, operator=args.operator, world=args.world)
        if args.on_help:
            on_help = OnHelpCommand(args.on_help)
            sim.help.listeners.append(on_help)
            files.append(on_help)
        sim.runner.provenance = made
        capture = sim.capture
        if capture is not None:
            capture.stamp(made)  # the first line names the tree, so a replay runs it
            sim.runner.on_swap.append(lambda r: capture.stamp(r.provenance, after=1))
        visitor = coverage.attach(sim.runner, tree) if coverage.wanted(args) else None
        logs = transition_log.attach(args, sim.runner, sim.clock)
        if logs is not None:
            files.append(logs)
        monitor.watch(args, sim.runner, tree_path, files)
        if monitor.wanted(args):
            monitors = monitor.Monitors(args, sim.runner, clock=sim.clock, field=monitor.field_json(field),
                                        pose=lambda: sim.world.pose, on_flag=sim.flags.toggle, on_stop=sim.hold,
                                        on_help=lambda _resolved: sim.resolve_help(),
                                        out=report if report is not sys.stdout else sys.stderr)
            files.append(monitors)
            if not args.live:
                sim.runner.after_tick.append(monitor.Pacer(sim.clock, args.speed))
        interrupted: BaseException | None = None
        started = time.perf_counter()
        try:
            if args.live:
                from rowpilot.app.live.sim import LiveView

                result = LiveView(sim, speed=args.speed).run(duration)
            else:
                from rowpilot.app.sessions.until_done import UntilDone

                result = sim.run(duration, on_tick=UntilDone() if args.until_done else None)
        except (KeyboardInterrupt, Terminated) as exc:
            # Ctrl-C (or a TERM) ends the run between two ticks: report what ran, then exit 130 (143).
            StopSignals.handled()
            interrupted = exc
            sim.wall += time.perf_counter() - started
            result = sim.result()
        sim.close()
    finally:
        for fh in files:
            fh.close()
    result["tree"] = str(tree_path)
    result["seed"] = args.seed
    result["rate"] = args.rate
    if args.metrics is not None:
        text = json.dumps(result, indent=2)
        if str(args.metrics) == "-":
            print(text)
        else:
            try:
                args.metrics.write_text(text + "\n", encoding="utf-8")
            except OSError as exc:
                raise UsageError(f"{args.metrics}: cannot write: {exc.strerror}") from None
    if args.plot is not None:
        from rowpilot.sim.plot import plot

        plot(sim, result, args.plot)
    if not args.quiet:
        name = field_path if args.field else "default.yaml"
        world = "" if args.world == "2d" else f", world {args.world}"
        stopped = f" ({'interrupted' if isinstance(interrupted, KeyboardInterrupt) else 'terminated'} of {duration:g} s)" \
            if interrupted is not None else ""
        print(f"rowpilot sim: {field.name} ({name}), tree {Path(tree_path).name}, {result['sim_time']:.0f} s{stopped} "
              f"at {args.rate:g} Hz, seed {args.seed}{world}", file=report)
        if base is not None:
            print(f"  robot model            the field's geometry: {describe_base(base[0])} "
                  f"(the tree's robot: names what it assumes otherwise)", file=report)
        for differs in mismatches(tree.robot, field):
            print(f"  warning                the tree's robot: assumes {differs}", file=report)
        print(summary_text(result), file=report)
        if "mission_end" in result:
            print(f"  mission at the end     {result['mission_end']['said']}", file=report)
        for what, path in (("capture", args.record), ("trace", args.trace), ("metrics", args.metrics), ("plot", args.plot),
                           ("transitions", args.btlog), ("log", args.log)):
            if path is not None and str(path) != "-":
                print(f"  wrote {what} {path}", file=report)
    if interrupted is not None:
        raise interrupted  # run() says so on standard error and exits 130 (143)
    if visitor is not None:
        counts = coverage.Coverage()
        counts.add_run(tree_path, visitor, sim.runner.root)
        return coverage.finish(args, counts, report)
    return 0
