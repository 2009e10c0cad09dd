"""The ``rowpilot`` command: one subcommand per module of :mod:`rowpilot.commands`.

Errors in the user's files or arguments print one line and exit 2; nothing
the user wrote produces a traceback.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

from rowpilot import __version__
from rowpilot.commands import COMMANDS, UsageError
from rowpilot.yamlfile import FileError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="rowpilot", description="A behaviour-tree autopilot for row-crop robots.")
    parser.add_argument("--version", action="version", version=f"rowpilot {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for register in COMMANDS:
        register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (FileError, UsageError) as exc:
        print(f"rowpilot: {exc}" if isinstance(exc, UsageError) else str(exc), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    raise SystemExit(main())
