"""Helper processes (the monitor, the reload parser): fresh interpreters that share nothing with the control loop.

A helper is ``python -m rowpilot.app.helpers MODULE:FUNCTION`` started with
:mod:`subprocess`: it inherits only the sockets handed to it (``pass_fds``),
reads its arguments, pickled, from its standard input, and calls
``FUNCTION(*arguments, *sockets)`` of the module, imported as usual. It runs
:data:`NICENESS` nicer than the control process, so the OS prefers the tick
when the cores are busy. Not ``multiprocessing``: its ``fork`` would copy a
process that has threads (serial readers) and all its memory, and its ``spawn``
and ``forkserver`` run the parent's ``__main__`` script again in the child
(any script of the user's that starts a run without an ``if __name__ ==
"__main__":`` guard would start a second one). docs/safety.md has what a
helper costs to start.

"""

from __future__ import annotations

import os
import pickle
import socket
import subprocess
import sys
from typing import Any, Callable


#: How much nicer than the control process a helper runs: when the cores are busy, the OS runs the tick first.
NICENESS = 10


class Helper:
    """A running helper process (at :data:`NICENESS` above the control process's niceness)."""

    def __init__(self, target: str, args: tuple[Any, ...], sockets: list[socket.socket], name: str,
                 nice: int = NICENESS) -> None:
        self.name = name
        fds = [s.fileno() for s in sockets]
        for fd in fds:
            os.set_inheritable(fd, True)
        payload = pickle.dumps((fds, args), protocol=5)
        self.proc = subprocess.Popen([sys.executable, "-m", "rowpilot.app.helpers", target, str(nice)],
                                     stdin=subprocess.PIPE, pass_fds=fds, close_fds=True)
        try:
            assert self.proc.stdin is not None
            self.proc.stdin.write(payload)
            self.proc.stdin.close()
        except OSError:  # it died at once: its exit code says so
            pass

    @property
    def pid(self) -> int:
        return self.proc.pid

    @property
    def exitcode(self) -> int | None:
        return self.proc.poll()

    def is_alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, timeout: float = 5.0) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout)


def serve(target: str, nice: int = 0) -> None:
    """In the helper: read the arguments, rebuild the sockets (in the order given), call the target with them."""
    import importlib

    if nice:
        os.nice(nice)  # before anything else: its imports are the heaviest part of its start

    module, _, function = target.partition(":")
    main: Callable[..., Any] = getattr(importlib.import_module(module), function)
    fds, args = pickle.loads(sys.stdin.buffer.read())
    sockets = [socket.socket(fileno=fd) for fd in fds]
    main(*args, *sockets)


if __name__ == "__main__":
    serve(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 0)
