"""The field mission over fields and seeds: aisles, contacts, leaving the field, tracking, time.

    python benchmarks/field_mission.py [--seeds 0-4] [--jobs 2] [--out DIR] [FIELD ...]

Runs trees/field_mission.yaml on every field given (default: the shipped
fields and sim/fields/variants/nav_*.yaml) for each seed, until the mission
reaches the field's end (at most ``--limit`` s), and prints one line per run
and a table per field (the figures in docs/design/field-mission.md). It asserts nothing.
Until ``rowpilot sweep`` lands this is how the mission's spread is measured.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from rowpilot.core import keys
from rowpilot.sim.field import FIELDS_DIR, load_field
from rowpilot.app.sessions.sim import Simulation
from rowpilot.trees import FIELD_MISSION


def one(field: str, seed: int, limit: float) -> dict:
    sim = Simulation(load_field(field), FIELD_MISSION, rate=100.0, seed=seed)
    start = time.process_time()
    r = sim.run(limit, on_tick=lambda s: s.runner.get(keys.FIELD_STATE) == "END")
    r["cpu_time"] = time.process_time() - start
    r["ended"] = sim.runner.get(keys.FIELD_STATE) == "END"
    sim.close()
    r["field_file"], r["seed"] = field, seed
    r.pop("trail", None)
    return r


def seeds(spec: str) -> list[int]:
    a, _, b = spec.partition("-")
    return list(range(int(a), int(b or a) + 1))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("fields", nargs="*")
    p.add_argument("--seeds", default="0-4")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--limit", type=float, default=900.0)
    p.add_argument("--out", type=Path)
    p.add_argument("--quick", action="store_true", help="a smoke run in seconds (tests/benchmarks/): not figures")
    args = p.parse_args()
    if args.quick:
        args.seeds, args.jobs, args.limit, args.fields = "0", 1, 5.0, args.fields or [str(FIELDS_DIR / "default.yaml")]
    fields = args.fields or [str(FIELDS_DIR / "default.yaml"), str(FIELDS_DIR / "plants.yaml")] + sorted(
        str(f) for f in (FIELDS_DIR / "variants").glob("nav_*.yaml"))
    jobs = [(f, s) for f in fields for s in seeds(args.seeds)]
    results = []
    with ProcessPoolExecutor(args.jobs) as pool:
        for r in pool.map(one, *zip(*jobs), [args.limit] * len(jobs)):
            results.append(r)
            name = Path(r["field_file"]).stem
            print(f"{name:22s} seed {r['seed']}: aisles {r['aisles_completed']}/{r['aisles']}, turns "
                  f"{r['headland_turns_completed']}, contacts {r['collisions']}, left field {r['left_field'] is not None}, "
                  f"cross-track interior RMS {r['cross_track_interior_cm']['rms']} cm, min clearance "
                  f"{r['min_clearance_cm']} cm, end {'yes' if r['ended'] else 'no'} at {r['sim_time']:.0f} s, "
                  f"{r['sim_time'] / r['cpu_time']:.0f}x real time (CPU)", flush=True)
            if args.out:
                args.out.mkdir(parents=True, exist_ok=True)
                (args.out / f"{name}-{r['seed']}.json").write_text(json.dumps(r, indent=1))
    print("\n| field | runs | all aisles | contacts | left the field | stopped at the end | interior cross-track RMS, cm (max of runs) | time to the end, s (median) |")
    print("|---|---|---|---|---|---|---|---|")
    by: dict[str, list[dict]] = {}
    for r in results:
        by.setdefault(Path(r["field_file"]).stem, []).append(r)
    for name, rs in by.items():
        full = sum(r["aisles_completed"] == r["aisles"] for r in rs)
        contacts = sum(r["collisions"] for r in rs)
        left = sum(r["left_field"] is not None for r in rs)
        ended = sum(r["ended"] for r in rs)
        rms = max((r["cross_track_interior_cm"]["rms"] or 0.0) for r in rs)
        t = statistics.median(r["sim_time"] for r in rs)
        print(f"| {name} | {len(rs)} | {full}/{len(rs)} | {contacts} | {left} | {ended}/{len(rs)} | {rms} | {t:.0f} |")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
