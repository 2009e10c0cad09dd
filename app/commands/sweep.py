"""``rowpilot sweep SPEC.yaml [--scheduler ADDRESS] [--workers N] [--out DIR] [--resume] [--plot]``.

Many simulated runs on Dask distributed (the ``sweep`` extra): the spec's
fields x trees x seeds x flag schedules x tree parameters, each run as
``rowpilot sim --metrics`` runs it. Without ``--scheduler`` a LocalCluster
with one single-threaded worker process per core; with it, an existing
cluster (``dask scheduler`` / ``dask worker``, rowpilot installed on every
worker). Rows go to ``OUT/runs.jsonl`` as runs finish, then ``OUT/runs.csv``
(and ``runs.parquet`` with pyarrow) and ``OUT/summary.md``.
"""

from __future__ import annotations

import argparse
import importlib.util
import re
import sys
from pathlib import Path
from typing import Any

from rowpilot.app.commands import UsageError

EXIT_RUNS_FAILED = 1


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sweep",
        help="run fields x trees x seeds x parameters in the simulator on Dask (local or a cluster)",
        description="Run a sweep spec's simulated runs on Dask distributed and tabulate them per field and tree.",
        epilog="examples:\n  rowpilot sweep sweeps/example.yaml --out results/\n"
               "  rowpilot sweep sweeps/example.yaml --scheduler tcp://10.0.0.5:8786 --out results/ --resume",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("spec", type=Path, metavar="SPEC.yaml", help="the sweep spec (rowpilot schema --sweep describes it)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="an existing Dask scheduler, tcp://HOST:8786 (default: a LocalCluster on this machine)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="LocalCluster worker processes (default: one per core); with --scheduler, wait for N workers")
    p.add_argument("--out", type=Path, metavar="DIR", help="where rows and the summary go (default: sweep-<spec name>)")
    p.add_argument("--resume", action="store_true",
                   help="keep the rows already in DIR and run only the runs missing (or failed) there")
    p.add_argument("--plot", action="store_true", help="also draw DIR/summary.png (needs matplotlib)")
    p.add_argument("--dashboard", default="127.0.0.1:8787", metavar="ADDRESS",
                   help="the LocalCluster's dashboard address (default 127.0.0.1:8787, this machine only; "
                        ":PORT is 127.0.0.1 too; name a host to listen wider; 'none' for no dashboard)")
    p.add_argument("--dry-run", action="store_true", help="list the runs and the rowpilot sim command of each; run nothing")
    p.set_defaults(func=run)


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", name).strip("-") or "sweep"


def run(args: argparse.Namespace) -> int:
    from rowpilot.app.sweep import results, summary
    from rowpilot.app.sweep.engine import check_workers, client_for, execute, require_dask
    from rowpilot.app.sweep.progress import Progress
    from rowpilot.app.sweep.spec import load_spec

    if args.workers is not None and args.workers < 1:
        raise UsageError("--workers must be at least 1")
    spec = load_spec(args.spec)
    if args.dry_run:
        for r in spec.runs:
            extra = "".join(f" [{n}={v!r}]" for n, v in r.overrides)
            print(f"{r.index:4d} {r.key}  {r.sim_command(spec.path.parent)}{extra}")
        print(f"{len(spec.runs)} runs")
        return 0
    if args.plot:
        from rowpilot.sim.plot import PlotUnavailable, require

        try:
            require()
        except PlotUnavailable as exc:
            raise UsageError(str(exc)) from None
    out: Path = args.out or Path(f"sweep-{_slug(spec.name)}")
    journal = results.Journal(out / "runs.jsonl")
    if journal.path.exists() and not args.resume:
        raise UsageError(f"{out} already holds a sweep's rows; --resume continues it, or choose another --out")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"{out}: cannot create: {exc.strerror}") from None

    wanted = {r.key for r in spec.runs}
    rows: dict[str, dict[str, Any]] = {k: row for k, row in journal.read().items() if k in wanted and not row.get("error")}
    todo = [r for r in spec.runs if r.key not in rows]
    report = sys.stderr
    print(f"rowpilot sweep: {spec.name}: {len(spec.runs)} runs"
          + (f", {len(rows)} already in {out}" if rows else "") + f", {len(todo)} to run", file=report)
    status = 0
    if todo:
        require_dask()
        interrupted = False
        with client_for(args.scheduler, args.workers, None if args.dashboard == "none" else args.dashboard) as client:
            info = check_workers(client)
            where = args.scheduler or "a LocalCluster"
            print(f"  {len(info)} workers on {where}", file=report)
            if args.dashboard != "none" or args.scheduler:
                if importlib.util.find_spec("bokeh") is None:
                    print("  dashboard: not available (it needs bokeh)", file=report)
                else:
                    print(f"  dashboard: {client.dashboard_link}", file=report)
            progress = Progress(len(spec.runs), skipped=len(rows), stream=report)

            def on_rows(new: list[dict[str, Any]]) -> None:
                journal.append(new)
                for row in new:
                    rows[row["key"]] = row
                progress.update(len(new), sum(1 for r in new if r.get("error")))

            try:
                with progress:
                    execute(client, todo, spec.bundles, spec.overrides, on_rows, spec.batch)
            except KeyboardInterrupt:
                interrupted = True
            finally:
                journal.close()
        if interrupted:
            print(f"rowpilot sweep: interrupted; {len(rows)} of {len(spec.runs)} runs are in {journal.path}; "
                  "--resume runs the rest", file=report)
            return 130

    ordered = [rows[r.key] for r in spec.runs if r.key in rows]
    names = list(spec.overrides)
    cols = results.columns(ordered, names)
    results.write_csv(out / "runs.csv", ordered, cols)
    wrote = [out / "runs.csv"]
    if results.write_parquet(out / "runs.parquet", ordered, cols):
        wrote.append(out / "runs.parquet")
    groups = summary.summarise(ordered, names)
    (out / "summary.md").write_text(summary.markdown(groups, spec.name), encoding="utf-8")
    wrote.append(out / "summary.md")
    if args.plot:
        summary.plot(groups, ordered, names, out / "summary.png")
        wrote.append(out / "summary.png")
    print(summary.text(groups))
    failed = [(r, rows[r.key]) for r in spec.runs if rows.get(r.key, {}).get("error")]
    if failed:
        status = EXIT_RUNS_FAILED
        print(f"rowpilot sweep: {len(failed)} of {len(spec.runs)} runs failed:", file=report)
        for run_, row in failed[:10]:
            print(f"  {run_.sim_command(spec.path.parent)}{''.join(f' [{n}={v!r}]' for n, v in run_.overrides)}: {row['error']}",
                  file=report)
        if len(failed) > 10:
            print(f"  ... and {len(failed) - 10} more (the 'error' column of runs.csv)", file=report)
    print("  wrote " + ", ".join(str(p) for p in wrote), file=report)
    return status
