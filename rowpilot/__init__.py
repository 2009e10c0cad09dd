"""rowpilot: a behaviour-tree autopilot for small row-crop robots."""

import signal as _signal


#: True once a SIGINT arrived while the command's modules imported (rowpilot.app.cli.main returns 130 if it
#: gets that far: the SystemExit was swallowed on the way, inside a ``__del__`` or a callback).
interrupted_while_starting = False


def _interrupted_while_starting(signum: int, frame: object) -> None:
    # Ctrl-C while rowpilot's modules import (a second or more on a loaded machine) is exit 130, as it is
    # after start-up, not a KeyboardInterrupt traceback from deep inside an import; the command's
    # main() puts Python's own handler back first thing (rowpilot.app.cli.main).
    global interrupted_while_starting
    interrupted_while_starting = True
    raise SystemExit(130)


def _starting_the_command() -> bool:
    """True while the ``rowpilot`` command (or ``python -m rowpilot``) imports, in its main thread: never
    for a program that imports rowpilot as a library (a notebook's Ctrl-C must stay its own)."""
    import os
    import sys
    import threading

    return (os.path.basename(sys.argv[0]) in ("rowpilot", "-m") if sys.argv else False) \
        and threading.current_thread() is threading.main_thread() \
        and _signal.getsignal(_signal.SIGINT) is _signal.default_int_handler  # one the parent ignored stays so


if _starting_the_command():
    _signal.signal(_signal.SIGINT, _interrupted_while_starting)

from rowpilot import compiled as _compiled  # noqa: E402

__version__ = "0.1.0"

# Before any compiled module is imported: their first import picks the compiled build, or their sources if it is stale (rowpilot/compiled.py).
_compiled.install()
