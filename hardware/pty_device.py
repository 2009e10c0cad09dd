"""A serial device emulated on a pseudo-terminal: the host opens ``path`` like a real port.

The emulator owns the master side. Linux reports EIO on the master while no
process has the slave open, which is how an emulator sees the host plug in
(an Arduino resets on that) and go away. ``unplug()`` closes the master, so
the host's next read or write fails as it would on a pulled USB cable;
``plug()`` makes a fresh pty and, when a ``link`` path is given, points that
symlink at it (as udev's /dev/serial/by-id links do), so the host can
reconnect by the same name.
"""

from __future__ import annotations

import errno
import os
import tty
from pathlib import Path


class PtyDevice:
    """The master end of a pty, with non-blocking reads and writes that never raise."""

    def __init__(self, link: str | Path | None = None) -> None:
        self.link = Path(link) if link is not None else None
        self.master: int | None = None
        self.tty_path = ""
        self.host_connected = False
        self.received = bytearray()  # everything the host ever wrote
        self.written = 0
        self.plug()

    @property
    def path(self) -> str:
        """The name the host opens: the symlink if there is one, else the pty itself."""
        return str(self.link) if self.link is not None else self.tty_path

    def plug(self) -> None:
        master, slave = os.openpty()
        # Raw before anyone opens it: a cooked pty would echo the device's
        # output back to it and mangle binary frames.
        tty.setraw(slave)
        self.tty_path = os.ttyname(slave)
        os.close(slave)
        os.set_blocking(master, False)
        self.master = master
        self.host_connected = False
        if self.link is not None:
            tmp = self.link.with_name(self.link.name + ".new")
            if tmp.is_symlink() or tmp.exists():
                tmp.unlink()
            tmp.symlink_to(self.tty_path)
            os.replace(tmp, self.link)

    def unplug(self) -> None:
        if self.link is not None and self.link.is_symlink():
            self.link.unlink()
        if self.master is not None:
            os.close(self.master)
        self.master = None
        self.host_connected = False

    def read(self) -> bytes:
        """Bytes from the host; updates ``host_connected``."""
        if self.master is None:
            return b""
        chunks = []
        while True:
            try:
                data = os.read(self.master, 4096)
            except BlockingIOError:
                self.host_connected = True
                break
            except OSError as exc:
                if exc.errno == errno.EIO:  # no host has the port open
                    self.host_connected = False
                    break
                raise
            if not data:
                break
            self.host_connected = True
            chunks.append(data)
        out = b"".join(chunks)
        self.received += out
        return out

    def write(self, data: bytes) -> int:
        """Send to the host; bytes that do not fit (a host not reading) are dropped, as a UART would."""
        if self.master is None or not data or not self.host_connected:
            return 0
        try:
            n = os.write(self.master, data)
        except (BlockingIOError, OSError):
            return 0
        self.written += n
        return n

    def close(self) -> None:
        self.unplug()
