"""The flag line protocol: an arm or battery controller reports the current flag set.

ASCII lines at 9600 8N1 (the default; any baud works), ``\\n``-terminated::

    F basketFull batteryLow*HH

``F``, then the flags that are set now, separated by single spaces (none at all
means no flag is set: ``F*46``), then ``*HH``, the XOR of every byte before the
``*`` in upper-case hex. Each line replaces the whole set, so a lost line is
corrected by the next; the controller sends one at least every 250 ms, and the
host treats a silent controller (default 1 s) as a fault. Lines with a bad
checksum or too long are dropped and counted; unknown flag names in a good
line are dropped and counted, the known ones kept.
"""

from __future__ import annotations

from typing import Iterable

from rowpilot.core.wire.servo_bridge import checksum

DEFAULT_BAUD = 9600
MAX_LINE = 256


def encode(flags: Iterable[str]) -> bytes:
    body = b" ".join([b"F", *(f.encode("ascii") for f in sorted(flags))])
    return b"%s*%02X\n" % (body, checksum(body))


class FlagLineDecoder:
    """Bytes in any chunking -> the flag sets of the complete, valid lines."""

    def __init__(self, known: Iterable[str] | None = None) -> None:
        self.known = None if known is None else frozenset(known)
        self._line = bytearray()
        self._overflow = False
        self.accepted = 0
        self.dropped = 0  # malformed lines
        self.unknown = 0  # unknown flag names in good lines

    def feed(self, data: bytes) -> list[frozenset[str]]:
        out: list[frozenset[str]] = []
        for line in self._lines(data):
            flags = self._parse(line)
            if flags is None:
                self.dropped += 1
            else:
                self.accepted += 1
                out.append(flags)
        return out

    def _lines(self, data: bytes) -> list[bytes]:
        lines = []
        start = 0
        while True:
            nl = data.find(b"\n", start)
            if nl < 0:
                break
            chunk = data[start:nl]
            if self._overflow or len(self._line) + len(chunk) > MAX_LINE:
                self.dropped += 1
            else:
                lines.append(bytes(self._line + chunk).rstrip(b"\r"))
            self._line.clear()
            self._overflow = False
            start = nl + 1
        rest = data[start:]
        if len(self._line) + len(rest) > MAX_LINE:
            self._overflow = True
            self._line.clear()
        elif not self._overflow:
            self._line += rest
        return lines

    def _parse(self, line: bytes) -> frozenset[str] | None:
        star = line.rfind(b"*")
        if star < 0 or len(line) - star != 3:
            return None
        body = line[:star]
        try:
            if int(line[star + 1 :], 16) != checksum(body):
                return None
            words = body.decode("ascii").split(" ")
        except (ValueError, UnicodeDecodeError):
            return None
        if words[0] != "F" or any(not w for w in words[1:]):
            return None
        flags = frozenset(words[1:])
        if self.known is not None and not flags <= self.known:
            self.unknown += len(flags - self.known)
            flags &= self.known
        return flags
