"""Tree-file tools: JSON Schema validation of every shipped tree, loading, and command start-up.

    python benchmarks/trees.py [--runs N]

Prints figures for docs/maintainers/performance.md; it asserts nothing. The schema is measured
side by side with the same schema whose node is a ``oneOf`` over the kinds
(the form before it was dispatched on the kind key with if/then), on the
same trees in the same run; the oneOf form is run once per tree (seconds).
"""

from __future__ import annotations

import argparse
import copy
import platform
import statistics
import subprocess
import sys
import time
from importlib.metadata import version
from pathlib import Path

import jsonschema
import yaml

from rowpilot.trees import TREES_DIR, load_tree
from rowpilot.trees.schema import tree_schema


def one_of_schema(schema: dict) -> dict:
    """The same definitions with the node as a oneOf over the kinds (every subtree re-checked once per kind)."""
    s = copy.deepcopy(schema)
    refs = [t["then"] for t in s["$defs"]["node"]["allOf"]]
    s["$defs"]["node"] = {"oneOf": refs}
    return s


def timed(fn, runs: int) -> list[float]:
    out = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        out.append(time.perf_counter() - start)
    return out


def fmt(xs: list[float], unit: float = 1e3, suffix: str = "ms") -> str:
    med = statistics.median(xs) * unit
    return f"{med:.1f} {suffix} (min {min(xs) * unit:.1f}, max {max(xs) * unit:.1f})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--quick", action="store_true", help="a smoke run in seconds (tests/benchmarks/): not figures")
    args = ap.parse_args()
    if args.quick:
        args.runs = 1
    print(f"machine: {platform.machine()}, {platform.python_implementation()} {platform.python_version()}, "
          f"jsonschema {version('jsonschema')}, py_trees {version('py_trees')}")
    schema = tree_schema()
    dispatched = jsonschema.Draft202012Validator(schema)
    one_of = jsonschema.Draft202012Validator(one_of_schema(schema))
    print(f"\n{'tree':24} {'lines':>5}  {'schema, if/then (median of ' + str(args.runs) + ')':38} {'oneOf, once':>12}  ratio  load_tree")
    for path in sorted(TREES_DIR.glob("*.yaml")):
        data = yaml.safe_load(path.read_text())
        fast = timed(lambda: dispatched.validate(data), args.runs)
        # --quick: the oneOf form (seconds a tree) on the original's tree only, and one load
        slow = timed(lambda: one_of.validate(data), 1)[0] if not args.quick or path.name == "mission.yaml" else None
        load = timed(lambda: load_tree(path), 1 if args.quick else max(3, args.runs // 4))
        print(f"{path.name:24} {len(path.read_text().splitlines()):5}  {fmt(fast):38} "
              + (f"{slow * 1e3:9.0f} ms  {slow / statistics.median(fast):5.0f}×" if slow is not None else f"{'-':>12}  {'-':>6}")
              + f"  {fmt(load)}")
    starts = 1 if args.quick else 5
    print(f"\nprocess start-up (median of {starts}):")
    for argv in (["--help"], ["validate", str(TREES_DIR / "mission.yaml")], ["schema"]):
        xs = timed(lambda: subprocess.run([sys.executable, "-m", "rowpilot", *argv], capture_output=True, check=True), starts)
        print(f"  rowpilot {' '.join(a if not a.startswith('/') else Path(a).name for a in argv):32} {fmt(xs)}")


if __name__ == "__main__":
    main()
