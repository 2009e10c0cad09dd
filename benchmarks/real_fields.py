"""The field mission over generated real fields (issue 20): the sweep, its table per profile, and the targets.

    python benchmarks/real_fields.py [--per-profile K | --seeds A-B] [--workers 1] [--out DIR] [--tree TREE] [--plot-worst]

Runs what a user runs: ``rowpilot sweep`` on a spec like
``sweeps/real_fields.yaml`` (fields drawn from
``sim/fields/generators/realistic.yaml`` with seeds 0-199, each run with
its field's seed, ``--operator 60``). ``--per-profile K`` runs a part of it
stratified by profile: the first K seeds of each of the four profiles
(straight or curved rows, continuous edges or single plants) among seeds
0-199; ``--seeds A-B`` the fields of seeds A to B (both included). It prints the sweep's table, the load average before and after, then
each target (docs/real-fields.md) with its figure and PASS or FAIL:

- aisles completed >= 99.5 %, pooled per profile;
- no contact, no run leaving the field;
- the interior cross-track RMS of every run <= 3 cm (<= 5 cm with curved rows);
- metres driven per call for help >= 5,000, pooled over all runs;
- no call where a way past was (the issue's "no intervention at all where every blockage could be
  passed"): each call is judged by its answer against the field's truth (sim/blockages.py): the
  operator took away an obstacle that left no way past (a call the mission needed), one that
  blocked an aisle's end (passable only by backing out along the aisle, which the mission does not
  do), one that left room, or placed the robot back (nothing to take away: the mission was lost or
  stuck); the metres per call the mission could have spared are printed beside;
- no silent stop: no run ends with aisles left undone and no call for help standing (a robot that
  stands still without a word is the failure the calls for help are there to prevent).

the calls for help counted by reason, and the worst run's ``rowpilot sim`` command (with ``--plot-worst``, its plot).
It asserts nothing; tests/sim/test_real_fields_mission.py holds the
mission to the issue's cases (a crate passed, a pallet that ends in a call
for help, any start aisle).
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SPEC = REPO / "sim" / "fields" / "generators" / "realistic.yaml"
TREE = REPO / "trees" / "field_mission.yaml"
SEEDS = range(200)

#: The issue's targets.
AISLES_PCT = 99.5
RMS_CM, RMS_CURVED_CM = 3.0, 5.0
M_PER_CALL = 5000.0
NO_WAY = "no way past"  # sim/blockages.py's class of an obstacle nothing gets past


def chosen_seeds(per_profile: int | None) -> list[int]:
    """All of seeds 0-199, or the first ``per_profile`` of each profile among them."""
    if per_profile is None:
        return list(SEEDS)
    from rowpilot.sim.generate import generate, load_generator

    spec = load_generator(SPEC)
    taken: dict[str, list[int]] = {}
    for seed in SEEDS:
        profile = generate(spec, seed)["profile"]
        mine = taken.setdefault(profile, [])
        if len(mine) < per_profile:
            mine.append(seed)
    return sorted(s for seeds in taken.values() for s in seeds)


def seed_range(text: str) -> list[int]:
    """``A-B`` (or ``A``): the seeds A to B, both included."""
    lo, _, hi = text.partition("-")
    try:
        a, b = int(lo), int(hi or lo)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: want A-B, two whole numbers") from None
    if not 0 <= a <= b:
        raise argparse.ArgumentTypeError(f"{text!r}: want 0 <= A <= B")
    return list(range(a, b + 1))


def write_spec(out: Path, seeds: list[int], tree: Path, duration: str = "field", until_done: bool = True) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    path = out / "spec.yaml"
    gen = os.path.relpath(SPEC, out.resolve())  # relative: the summary names the spec as the sweep's spec does
    path.write_text(f"name: real_fields\nfields: [{{generate: {gen}, seeds: [{', '.join(map(str, seeds))}]}}]\n"
                    f"trees: [{tree.resolve()}]\nseeds: field\nduration: {duration}\noperator: 60\n"
                    f"until_done: {'true' if until_done else 'false'}\n",
                    encoding="utf-8")
    return path


def num(row: dict, col: str) -> float | None:
    v = row.get(col)
    try:
        return None if v in (None, "") else float(v)
    except ValueError:
        return None


def targets(rows: list[dict]) -> list[tuple[str, str, bool]]:
    """(what, figure, met) per target; per profile, then pooled."""
    out = []
    ok = [r for r in rows if not r.get("error")]
    profiles = sorted({r["group"] for r in ok})
    for group in profiles:
        mine = [r for r in ok if r["group"] == group]
        done = sum(num(r, "aisles_covered") or 0 for r in mine)
        total = sum(num(r, "aisles") or 0 for r in mine)
        pct = 100.0 * done / total if total else 0.0
        out.append((f"{group}: aisles completed", f"{pct:.2f} % ({done:.0f}/{total:.0f})", pct >= AISLES_PCT))
        contacts = sum(num(r, "collisions") or 0 for r in mine)
        out.append((f"{group}: contacts", f"{contacts:.0f}", contacts == 0))
        left = sum(1 for r in mine if num(r, "left_field.t") is not None)
        out.append((f"{group}: runs leaving the field", f"{left}", left == 0))
        rms = [v for r in mine if (v := num(r, "cross_track_interior_cm.rms")) is not None]
        limit = RMS_CURVED_CM if "curved" in group else RMS_CM
        worst = max(rms) if rms else float("nan")
        out.append((f"{group}: interior cross-track RMS, worst run", f"{worst:.1f} cm (limit {limit:g})",
                    bool(rms) and worst <= limit))
    distance = sum(num(r, "distance_m") or 0 for r in ok)
    calls = sum(num(r, "interventions.count") or 0 for r in ok)
    per = distance / calls if calls else float("inf")
    out.append(("all: metres per call for help", f"{per:,.0f} m ({distance:,.0f} m, {calls:.0f} calls)",
                per >= M_PER_CALL))
    # A run that ended with aisles left and no call standing stopped without a word.
    silent = [r["seed"] for r in ok if (num(r, "aisles_covered") or 0) < (num(r, "aisles") or 0)
              and num(r, "interventions.resolved_s.null") in (None, 0.0)]
    out.append(("all: silent stops (aisles left, no call standing at the end)",
                f"{len(silent)}" + (f" (seeds {', '.join(silent)})" if silent else ""), not silent))
    judged = judge_calls(ok)
    needed = judged.get(NO_WAY, 0)
    spare = calls - needed
    out.append(("all: calls where a way past was (all calls but those for an obstacle that left none)",
                f"{spare:.0f} of {calls:.0f}: {distance / spare if spare else float('inf'):,.0f} m per such call",
                spare == 0))
    failed = len(rows) - len(ok)
    out.append(("all: runs that raised", f"{failed}", failed == 0))
    return out


def judge_calls(rows: list[dict]) -> dict[str, int]:
    """Calls for help by what their answer shows (sim/blockages.py): the obstacle's way past, or the operator's act.

    Keys: "no way past", "blocks an aisle's end", "room" (an obstacle taken
    away), "placed" (the robot put back in its aisle, nothing in the way),
    "tucked" (canopy tucked back), "unanswered" (no answer recorded: it
    cleared by itself, or the run ended first).
    """
    from rowpilot.sim.blockages import way_past
    from rowpilot.sim.generate import generated_field, load_generator

    spec = load_generator(SPEC)
    out: dict[str, int] = {}
    for r in rows:
        calls = int(num(r, "interventions.count") or 0)
        if not calls:
            continue
        field = generated_field(spec, int(r["seed"]))
        by_name = {o.name: o for o in field.obstacles}
        acts = [a for a in (r.get("operator.action") or "").split(" | ") if a]
        whats = (r.get("operator.what") or "").split(" | ")
        for act, what in zip(acts, whats):
            kind = way_past(field, by_name[what]) if act == "removed" and what in by_name else act
            out[kind] = out.get(kind, 0) + 1
        if calls > len(acts):
            out["unanswered"] = out.get("unanswered", 0) + calls - len(acts)
    return out


def calls_by_reason(rows: list[dict]) -> list[tuple[str, int, list[str]]]:
    """(reason, calls, seeds) for each kind of call for help (its text before the first colon), most calls first."""
    calls: dict[str, int] = {}
    seeds: dict[str, list[str]] = {}
    for r in rows:
        for reason in filter(None, (r.get("interventions.reason") or "").split(" | ")):
            kind = reason.split(":")[0].strip()
            calls[kind] = calls.get(kind, 0) + 1
            if r["seed"] not in seeds.setdefault(kind, []):
                seeds[kind].append(r["seed"])
    return sorted(((k, n, seeds[k]) for k, n in calls.items()), key=lambda t: (-t[1], t[0]))


def worst(rows: list[dict]) -> dict | None:
    ok = [r for r in rows if not r.get("error")]
    if not ok:
        return None
    return min(ok, key=lambda r: ((num(r, "aisles_covered") or 0) / max(num(r, "aisles") or 1, 1),
                                  -(num(r, "collisions") or 0), -(num(r, "interventions.count") or 0)))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--per-profile", type=int, metavar="K", help="run the first K fields of each profile (default: all 200)")
    p.add_argument("--seeds", type=seed_range, metavar="A-B", help="run the fields of seeds A to B, both included")
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--out", type=Path, default=Path("sweep-real_fields"))
    p.add_argument("--tree", type=Path, default=TREE)
    p.add_argument("--plot-worst", type=Path, metavar="PNG", help="draw the worst run (rowpilot sim --plot)")
    p.add_argument("--quick", action="store_true", help="one field for 20 s, in a temporary folder: a smoke run, not figures")
    args = p.parse_args()
    if args.quick:
        import tempfile

        args.out = Path(tempfile.mkdtemp(prefix="rowpilot-real-fields-"))
        seeds = chosen_seeds(None)[:1]
        spec = write_spec(args.out, seeds, args.tree, duration="20", until_done=False)
    else:
        seeds = args.seeds if args.seeds is not None else chosen_seeds(args.per_profile)
        spec = write_spec(args.out, seeds, args.tree)
    load_before = os.getloadavg()
    start = time.monotonic()
    cmd = [sys.executable, "-m", "rowpilot", "sweep", str(spec), "--workers", str(args.workers), "--out", str(args.out),
           "--dashboard", "none", "--resume"]
    print("$", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=False)
    wall = time.monotonic() - start
    load_after = os.getloadavg()
    with open(args.out / "runs.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    print(f"\n{len(rows)} runs (seeds {seeds[0]}..{seeds[-1]}, {len(seeds)} fields), {wall / 60:.1f} min wall; "
          f"load average {load_before[0]:.1f} before, {load_after[0]:.1f} after ({os.cpu_count()} cores)")
    print("\ntargets:")
    for what, figure, met in targets(rows):
        print(f"  {'PASS' if met else 'FAIL'}  {what}: {figure}")
    judged = judge_calls([r for r in rows if not r.get("error")])
    if judged:
        print("\ncalls for help by their answer (sim/blockages.py):")
        for kind, n in sorted(judged.items(), key=lambda kv: -kv[1]):
            print(f"  {n:4d}  {kind}")
    reasons = calls_by_reason(rows)
    if reasons:
        print("\ncalls for help by reason (calls, runs):")
        for kind, n, where in reasons:
            print(f"  {n:4d}  {len(where):3d} runs  {kind}  (seeds {', '.join(where[:12])}{' ...' if len(where) > 12 else ''})")
    w = worst(rows)
    if w is not None:
        n = int(w["seed"])
        field = args.out / f"realistic-{n}.yaml"
        sim = (f"rowpilot sim {field} --tree {args.tree} --seed {n} --duration {float(w['duration']):g} --operator 60 "
               "--until-done")
        print(f"\nworst run: seed {n} ({w['group']}): {w.get('aisles_covered')}/{w.get('aisles')} aisles, "
              f"{w.get('collisions')} contacts, {w.get('interventions.count')} calls for help\n"
              f"  rowpilot field generate {SPEC} --seed {n} -o {field} && {sim}")
        if args.plot_worst:
            subprocess.run([sys.executable, "-m", "rowpilot", "field", "generate", str(SPEC), "--seed", str(n), "-o",
                            str(field)], check=True)
            subprocess.run([sys.executable, "-m", "rowpilot", *sim.split()[1:], "--plot", str(args.plot_worst), "--quiet"],
                           check=True)
            print(f"  drew {args.plot_worst}")


if __name__ == "__main__":
    main()
