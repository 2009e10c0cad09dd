"""``rowpilot test PATH... [-j N | --scheduler ADDRESS] [--coverage] [-m 'not slow']``: run scenario files.

Every scenario file named (or under a folder named) is read first: a bad one
is ``file:line:col: message`` and exit 2, before anything runs. Then they
run side by side (app/testing/parallel.py), one line each as they finish;
for a failure, each expectation that broke with its first tick and the
values seen there, and a ``rowpilot replay`` line to look at that moment (a
simulated scenario is run once more to record its capture: a run depends
only on its files and seed, so it is the same run). Exit 1 if any failed.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from rowpilot.app.errors import UsageError
from rowpilot.app.testing import coverage as cov


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "test",
        help="run scenario files: a mission's expected behaviour, checked after every tick",
        description="Run scenario files (*.scenario.yaml: a tree, a world, flags, stand-ins, expectations) "
                    "and report each; exit 1 if any failed, 2 if a file is bad.",
        epilog="examples:\n  rowpilot test scenarios/\n  rowpilot test scenarios/ -m 'not slow' --coverage\n"
               "  rowpilot test scenarios/field/go_home.scenario.yaml -j 1",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("paths", type=Path, nargs="+", metavar="PATH", help="scenario files, or folders holding them")
    p.add_argument("-j", "--jobs", type=int, metavar="N", help="worker processes (default: one per core)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on this Dask scheduler (tcp://host:8786) instead")
    p.add_argument("-m", "--marker", choices=["slow", "not slow"], help="only the slow ones, or all but them")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="where the captures of failed simulations go (default: a folder in the temporary directory)")
    p.add_argument("--quiet", "-q", action="store_true", help="only failures and the summary")
    cov.add_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from rowpilot.app.testing.parallel import default_jobs, run_dask, run_local
    from rowpilot.app.testing.report import summary
    from rowpilot.app.testing.run import Outcome
    from rowpilot.app.testing.scenario import find_scenarios, load_scenario
    from rowpilot.core.yamlfile import FileError, FileErrors

    if args.jobs is not None and args.jobs < 1:
        raise UsageError("--jobs must be 1 or more")
    if args.scheduler and args.jobs:
        raise UsageError("--jobs is for local processes; with --scheduler the cluster's workers run them")
    paths = find_scenarios(args.paths)
    if not paths:
        raise UsageError(f"no scenario files (*.scenario.yaml) in {', '.join(map(str, args.paths))}")
    errors, loaded = [], {}
    for p in paths:
        try:
            loaded[p] = load_scenario(p)
        except FileErrors as exc:
            errors.extend(exc.errors)
        except FileError as exc:
            errors.append(exc)
    if errors:
        raise errors[0] if len(errors) == 1 else FileErrors(errors)
    if args.marker:
        paths = [p for p in paths if loaded[p][0].slow == (args.marker == "slow")]
    with_cov = cov.wanted(args)
    out = sys.stdout
    outcomes: list[Outcome] = []
    jobs = args.jobs or default_jobs()
    start = time.perf_counter()

    def done(o: Outcome) -> None:
        outcomes.append(o)
        if not (args.quiet and o.passed):
            print(summary(o), file=out, flush=True)

    if args.scheduler:
        run_dask(args.scheduler, [(p, *loaded[p]) for p in paths], with_cov, done)
    else:
        run_local(paths, jobs, with_cov, {}, done)
    wall = time.perf_counter() - start
    failed = [o for o in outcomes if not o.passed]
    if failed:
        _explain(failed, args, jobs, out)
    passed = len(outcomes) - len(failed)
    where = f"on {args.scheduler}" if args.scheduler else f"{min(jobs, len(paths))} process{'es' if min(jobs, len(paths)) > 1 else ''}"
    print(f"{len(outcomes)} scenario{'s' if len(outcomes) != 1 else ''}: {passed} passed, {len(failed)} failed "
          f"in {wall:.1f} s ({where})", file=out)
    code = 1 if failed else 0
    if with_cov:
        c = cov.Coverage()
        for o in outcomes:
            if o.coverage:
                c.merge_data(o.coverage)
        code = max(code, cov.finish(args, c, out))
    return code


def _explain(failed, args, jobs: int, out) -> None:
    """Each broken expectation's line, and the replay line of the moment it broke."""
    from rowpilot.app.testing.parallel import run_local
    from rowpilot.app.testing.report import broken_lines, capture_folder, capture_path, replay_line

    folder = capture_folder(args.out)
    records = {Path(o.path): capture_path(folder, o.path) for o in failed if o.broken and o.simulated}
    again: dict[str, object] = {}
    if records:
        folder.mkdir(parents=True, exist_ok=True)
        run_local(list(records), jobs, False, records, lambda o: again.__setitem__(o.path, o))
    print("", file=out)
    for o in sorted(failed, key=lambda o: o.path):
        for line in broken_lines(o):
            print(line, file=out)
        capture = records.get(Path(o.path)) if o.simulated else o.capture
        if o.first is not None and capture is not None:
            rerun = again.get(o.path)
            note = ""
            if o.simulated and getattr(getattr(rerun, "first", None), "tick", None) != o.first.tick:
                note = "  (the recorded run broke elsewhere: does a custom leaf read the wall clock?)"
            print(f"  {replay_line(o, capture)}{note}", file=out)
