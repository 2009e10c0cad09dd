"""The ``rowpilot`` command: one subcommand per module of :mod:`rowpilot.app.commands`.

Errors in the user's files or arguments print one line and exit 2; nothing
the user wrote produces a traceback.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

import rowpilot
from rowpilot import __version__
from rowpilot.app.commands import COMMANDS, UsageError, register


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The parser; only the command named in ``argv`` (if any) has its module imported."""
    parser = argparse.ArgumentParser(
        prog="rowpilot",
        description="A behaviour-tree autopilot for row-crop robots. 'rowpilot COMMAND --help' tells more.",
        epilog="example: rowpilot sim    (the shipped mission in the default simulated field)",
    )
    parser.add_argument("--version", action="version", version=f"rowpilot {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    words = [a for a in (sys.argv[1:] if argv is None else argv) if not a.startswith("-")]
    register(sub, words[0] if words and words[0] in COMMANDS else None)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    import signal

    import threading

    from rowpilot.app.commands.signals import EARLY_SIGINTS, interrupt_before_the_run

    EARLY_SIGINTS.clear()  # main() may run again in one process (tests): only this command's count
    if rowpilot.interrupted_while_starting:  # its SystemExit was swallowed while the modules imported
        return 130
    if threading.current_thread() is threading.main_thread() and signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        # rowpilot/__init__.py's start-up handler ends here: Python's KeyboardInterrupt, remembered until the
        # command's StopSignals block, so that one swallowed on the way still stops it
        signal.signal(signal.SIGINT, interrupt_before_the_run)
    try:  # importing the command's module takes a moment: Ctrl-C then is exit 130 too, not a traceback
        parser = build_parser(argv)
        args = parser.parse_args(argv)  # --help exits here, before anything heavy is imported
        from rowpilot.core.yamlfile import FileError
    except KeyboardInterrupt:
        return 130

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
