"""``rowpilot field generate SPEC.yaml --seed N [-o FIELD.yaml]``: draw a field file from a generator spec."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rowpilot.app.errors import UsageError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "field",
        help="draw field files from a generator spec of ranges",
        description="Work with field files. 'rowpilot field generate SPEC --seed N -o FIELD' draws one field "
        "from the ranges of a generator spec (sim/fields/generators/realistic.yaml is the shipped one); the same spec "
        "and seed give the same file.",
        epilog="example:\n  rowpilot field generate sim/fields/generators/realistic.yaml --seed 7 -o field-7.yaml\n"
               "  rowpilot sim field-7.yaml --operator 60",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    what = p.add_subparsers(dest="field_command", metavar="COMMAND", required=True)
    g = what.add_parser("generate", help="draw one field file from a generator spec",
                        description="Draw one field file from the ranges of a generator spec.")
    g.add_argument("spec", type=Path, metavar="SPEC", help="generator spec (e.g. sim/fields/generators/realistic.yaml)")
    g.add_argument("--seed", type=int, default=0, metavar="N", help="which field of the spec (default 0)")
    g.add_argument("--output", "-o", type=Path, metavar="FIELD", help="write the field here ('-' or absent: standard output)")
    g.set_defaults(func=generate)


def generate(args: argparse.Namespace) -> int:
    from rowpilot.sim.generate import field_text, load_generator

    if args.seed < 0:
        raise UsageError("--seed must be 0 or more")
    text = field_text(load_generator(args.spec), args.seed)
    if args.output is None or str(args.output) == "-":
        sys.stdout.write(text)
        return 0
    try:
        args.output.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise UsageError(f"{args.output}: cannot write: {exc.strerror}") from None
    print(f"rowpilot field: wrote {args.output}", file=sys.stderr)
    return 0
