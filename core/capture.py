"""Captures and traces (tests/data/spec/replay-format.md): reading, writing, and replay sources.

A capture line is one control tick of inputs: ``lidar`` (bytes as Latin-1
text), ``flags``, optional ``t``. rowpilot writers add three optional keys the
spec allows ("writers may add keys"): ``protocol`` (``rplidar`` when the
bytes are RPLIDAR samples; absent means ascii), ``clock``, the monotonic seconds the
leaves saw at that tick (live runs and the simulator bind a clock, so a replay
of their capture makes the same staleness decisions), and ``faults``, the
run-time fault keys the runner set that tick (a late tick, say). Captures
without them replay with no clock and no faults, as the original had none.
``/faults/tree_failed`` is recorded too but is the tree's own outcome: replay
derives it again rather than imposing it.

Which tree made a capture (:class:`Provenance`) is three more keys, on the
first line and again on the first line after a hot reload swapped the tree:
``rowpilot`` (the version), ``tree`` (the tree file's absolute path) and
``tree_sha256`` (the digest of the files it was built from,
:mod:`rowpilot.app.provenance`). Readers that do not know them ignore them.

Reading is strict and streamed, from a file, a pipe, a FIFO or standard
input (``-``): every line is checked against the format
(types, flag and fault names, no NaN or Infinity, bounded integers, depth and
length, a clock that never goes backwards); the first bad line is one
``file:line:col: message`` error. Writing is in whole lines (:class:`LineFile`).
"""

from __future__ import annotations

import json
import math
import os
import re
import stat
import sys
import time
from dataclasses import dataclass, field
from json.encoder import encode_basestring_ascii
from pathlib import Path
from typing import IO, Any, Callable, Iterable, Iterator

from rowpilot.core import keys
from rowpilot.core.values import FLAG_NAMES
from rowpilot.core.yamlfile import FileError, Where


#: Bounds on what a capture line may hold, so no file can exhaust memory or the stack.
MAX_LINE_BYTES = 8 << 20  # a 1 Hz tick of a 256,000-baud RPLIDAR, JSON-escaped, is about 160 KB
MAX_DEPTH = 4  # a capture line nests two deep (the object, its lists); unknown keys get a little more
MAX_INT_DIGITS = 19  # fits an int64; Python would parse a 4,300-digit integer, then refuse to print it

# A JSON string (unterminated ones run to the end of the line) or a bracket: the depth scan's tokens.
_TOKENS = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"?|[\[\]{}]')


class CaptureError(FileError):
    """A malformed capture line: ``file:line:col: message`` (exit status 2)."""

    def __init__(self, where: Where, message: str, torn: bool = False) -> None:
        super().__init__(where, message)
        self.torn = torn  # a JSON syntax error: a line cut short would give one


#: A digest as the writers give it: 64 lowercase hexadecimal digits.
_SHA256 = re.compile(r"[0-9a-f]{64}")
_PROVENANCE_KEYS = ("rowpilot", "tree", "tree_sha256")


@dataclass(frozen=True)
class Provenance:
    """The tree a capture was recorded with: its absolute path, its content digest, the rowpilot version."""

    tree: str
    sha256: str
    rowpilot: str
    # The robot model's fields the run set before the tree's robot: (the simulated robot's geometry,
    # app/sessions/field_robot.py), so a replay builds the same leaves; none for the original tank.
    robot: dict[str, Any] = field(default_factory=dict, hash=False)

    def keys(self) -> dict[str, Any]:
        out: dict[str, Any] = {"rowpilot": self.rowpilot, "tree": self.tree, "tree_sha256": self.sha256}
        if self.robot:
            out["robot"] = dict(self.robot)
        return out


@dataclass(frozen=True, init=False)
class CaptureTick:
    lidar: bytes
    flags: frozenset[str] = frozenset()
    t: float | None = None
    clock: float | None = None
    faults: frozenset[str] = frozenset()
    protocol: str = "ascii"  # the LIDAR wire format of ``lidar``
    resolved: bool = False  # the operator pressed "resolved" before this tick (an input)
    help: dict[str, Any] | None = field(default=None, hash=False)  # the call for help raised or cleared this tick (an outcome)

    def __init__(self, lidar: bytes, flags: frozenset[str] = frozenset(), t: float | None = None,
                 clock: float | None = None, faults: frozenset[str] = frozenset(), protocol: str = "ascii",
                 resolved: bool = False, help: dict[str, Any] | None = None) -> None:
        # The dataclass's own __init__ of a frozen class sets each field through object.__setattr__: half
        # the cost of the capture line `rowpilot sim --record` makes a tick. One update of the instance's
        # dict makes the same object (the fields, their order and defaults, as declared above).
        self.__dict__.update(lidar=lidar, flags=flags, t=t, clock=clock, faults=faults, protocol=protocol,
                             resolved=resolved, help=help)

    def to_json(self, provenance: Provenance | None = None) -> str:
        if provenance is None and self.help is None:
            text = self._plain_json()
            if text is not None:
                return text
        line: dict[str, Any] = provenance.keys() if provenance is not None else {}
        if self.t is not None:
            line["t"] = round(self.t, 6)
        line["lidar"] = self.lidar.decode("latin-1")
        line["flags"] = sorted(self.flags)
        if self.clock is not None:
            line["clock"] = self.clock
        if self.faults:
            line["faults"] = sorted(self.faults)
        if self.protocol != "ascii":
            line["protocol"] = self.protocol
        if self.resolved:
            line["resolved"] = True
        if self.help is not None:
            line["help"] = self.help
        return json.dumps(line)

    def _plain_json(self) -> str | None:
        """:meth:`to_json`'s text, byte for byte, for a tick of plain values (finite floats, exact strs); else None.

        ``json.dumps`` of the line's dict cost about 8 µs a tick (the dict, and the C encoder set up
        anew at each call), a third of ``rowpilot sim --record``'s writing; this joins the same pieces
        with json's own string escaping (``encode_basestring_ascii``, what ``json.dumps`` calls) and
        ``float.__repr__`` (what it writes a finite float with). Anything else, NaN and the infinities
        among it, is left to ``json.dumps`` (tests/core/test_capture_line.py holds the two together).
        """
        parts = []
        t = self.t
        if t is not None:
            if type(t) is not float:
                return None
            t = round(t, 6)
            if not -_INF < t < _INF:
                return None
            parts.append(f'"t": {t!r}')
        lidar = self.lidar
        if type(lidar) is not bytes:
            return None
        parts.append('"lidar": ' + _json_str(lidar.decode("latin-1")))
        flags = _json_names(self.flags)
        if flags is None:
            return None
        parts.append('"flags": ' + flags)
        clock = self.clock
        if clock is not None:
            if type(clock) is not float or not -_INF < clock < _INF:
                return None
            parts.append(f'"clock": {clock!r}')
        if self.faults:
            faults = _json_names(self.faults)
            if faults is None:
                return None
            parts.append('"faults": ' + faults)
        protocol = self.protocol
        if protocol != "ascii":
            if type(protocol) is not str:
                return None
            parts.append('"protocol": ' + _json_str(protocol))
        if self.resolved:
            parts.append('"resolved": true')
        return "{" + ", ".join(parts) + "}"


_json_str = encode_basestring_ascii  # a str as json.dumps writes it (ensure_ascii, its default)
_INF = math.inf


def _json_names(names: frozenset[str]) -> str | None:
    """A set of names as ``json.dumps(sorted(names))`` writes it; None when one is not a str (json.dumps's to write)."""
    ordered = sorted(names)
    if any(type(n) is not str for n in ordered):
        return None
    return "[" + ", ".join(map(_json_str, ordered)) + "]"


def _tick(lidar: bytes, flags: frozenset[str], t: float | None, clock: float | None, faults: frozenset[str],
          protocol: str) -> CaptureTick:
    """``CaptureTick(...)`` for the readers: the same object, without the frozen dataclass's
    ``object.__setattr__`` per field (half the cost of reading a short line's values)."""
    tick = _new(CaptureTick)
    tick.__dict__.update(lidar=lidar, flags=flags, t=t, clock=clock, faults=faults, protocol=protocol)
    return tick


_new = object.__new__


class _Bad(Exception):
    """Raised by the JSON hooks; ``find`` locates the offending text for the column."""

    def __init__(self, message: str, find: str | None = None) -> None:
        super().__init__(message)
        self.find = find


def _no_constant(name: str) -> Any:
    raise _Bad(f"{name} is not a number JSON allows", find=name)


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _Bad(f"the number {text} is out of range", find=text)
    return value


def _bounded_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise _Bad(f"an integer of {len(text.lstrip('-'))} digits is out of range", find=text)
    return int(text)


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _Bad(f"duplicate key {key!r}", find=json.dumps(key))
        out[key] = value
    return out


_DECODER = json.JSONDecoder(parse_float=_finite_float, parse_int=_bounded_int, parse_constant=_no_constant,
                            object_pairs_hook=_no_duplicates)


def _column(text: str, key: str | None) -> int:
    """1-based column of ``"key":`` in the line (the value's key), else 1."""
    if key is not None:
        m = re.search(r'(?<!\\)' + re.escape(json.dumps(key)) + r'\s*:', text)
        if m:
            return m.start() + 1
    return 1


def _decode(text: str, file: str, line: int) -> Any:
    """The JSON value of one line, depth-bounded, with no NaN, Infinity, huge integer or duplicate key."""
    depth = 0
    # Nothing can nest deeper than its count of brackets (a capture line has two): scan only when it might.
    for m in _TOKENS.finditer(text) if text.count("[") + text.count("{") > MAX_DEPTH else ():
        ch = m.group()
        if ch in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                raise CaptureError(Where(file, line, m.start() + 1), f"nested deeper than {MAX_DEPTH} levels")
        elif ch in "]}":
            depth -= 1
    try:
        return _DECODER.decode(text)
    except json.JSONDecodeError as exc:
        raise CaptureError(Where(file, line, exc.colno), f"not JSON: {exc.msg}", torn=True) from None
    except _Bad as exc:
        col = text.find(exc.find) + 1 if exc.find else 1
        raise CaptureError(Where(file, line, max(col, 1)), str(exc)) from None
    except (RecursionError, ValueError) as exc:  # belt and braces: the scan above bounds both
        raise CaptureError(Where(file, line, 1), f"not a usable JSON line ({type(exc).__name__})") from None


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


_FLAG_SET = frozenset(FLAG_NAMES)
_FAULT_SET = frozenset(k for k in keys.KEYS if k.startswith("/faults/"))
_PROTOCOLS = frozenset({"ascii", "rplidar"})
_NUMBERS = (int, float)  # by type(), so a boolean is not a number
_NONE: list[str] = []


# The shape writers give a line (CaptureTick.to_json, the conformance captures): its keys in this
# order, json.dumps' separators. A line of this shape has no duplicate key, nests two deep and
# holds JSON numbers only (digits are [0-9]: the JSON decoder takes no other digits either).
_NUMBER = r"(-?(?:0|[1-9][0-9]*)(\.[0-9]+)?([eE][-+]?[0-9]+)?)"
_NAMES = r'\[((?:"[^"\\\x00-\x1f]*"(?:, "[^"\\\x00-\x1f]*")*)?)\]'
_SHAPE = re.compile(r'\{(?:"t": ' + _NUMBER + r', )?"lidar": ("[^"\\\x00-\x1f]*(?:\\.[^"\\\x00-\x1f]*)*"), "flags": ' + _NAMES
                    + r'(?:, "clock": ' + _NUMBER + r')?(?:, "faults": ' + _NAMES + r')?(?:, "protocol": "(ascii|rplidar)")?\}')
_scanstring = json.decoder.scanstring  # the JSON decoder's own string reader (strict: no raw control character)


def _number(text: str, fraction: str | None, exponent: str | None) -> int | float:
    """A JSON number as the strict decoder gives it: an int if written as one (bounded), else a finite float."""
    return _bounded_int(text) if fraction is None and exponent is None else _finite_float(text)


def _shaped(text: str) -> CaptureTick | None:
    """The tick of a line of the writers' shape, exactly as the strict path reads it; None for anything else.

    One regular expression instead of the JSON decoder with the strict hooks
    and the checks of the object (2 µs a line instead of 3); every line it does
    not take (another key order, spacing, an unknown key, any doubt at all)
    goes the strict way, which gives its own error.
    """
    m = _SHAPE.fullmatch(text)
    if m is None:
        return None
    t_text, t_frac, t_exp, lidar_json, flags_text, c_text, c_frac, c_exp, faults_text, protocol = m.groups()
    try:
        if "\\" in lidar_json:  # escapes: the JSON decoder's own reading of them
            lidar, end = _scanstring(text, m.start(4) + 1)
            if end != m.end(4):
                return None
        else:  # no escape, no quote, no control character: the text between the quotes is the string
            lidar = lidar_json[1:-1]
        flags = frozenset(flags_text[1:-1].split('", "')) if flags_text else frozenset()
        faults = frozenset(faults_text[1:-1].split('", "')) if faults_text else frozenset()
        if not (_FLAG_SET.issuperset(flags) and _FAULT_SET.issuperset(faults)):
            return None
        t = None if t_text is None else _number(t_text, t_frac, t_exp)
        clock = None if c_text is None else float(_number(c_text, c_frac, c_exp))
        return _tick(lidar.encode("latin-1"), flags, t, clock, faults, protocol or "ascii")
    except (ValueError, _Bad, UnicodeEncodeError):  # a bad escape, a number out of range, a char above U+00FF
        return None


def parse_line(text: str, file: str = "<capture>", line: int = 1) -> CaptureTick:
    """One capture line, checked strictly against replay-format.md (and rowpilot's optional keys)."""
    tick = _shaped(text)
    return tick if tick is not None else parse_line_strictly(text, file, line)


def parse_line_strictly(text: str, file: str = "<capture>", line: int = 1) -> CaptureTick:
    """:func:`parse_line` without the shortcut for the writers' shape: the line decoded as JSON and checked."""
    return _from_object(_decode(text, file, line), text, file, line)


def _provenance(obj: dict[str, Any], text: str, file: str, line: int) -> Provenance:
    """The tree keys of a line that has one of them (all three, strings, the digest 64 hex digits)."""
    for key in _PROVENANCE_KEYS:
        value = obj.get(key)
        if not isinstance(value, str) or not value:
            raise CaptureError(Where(file, line, _column(text, key) if key in obj else 1),
                               f"'{key}' must be a non-empty string (with {', '.join(_PROVENANCE_KEYS)} together)")
    if not _SHA256.fullmatch(obj["tree_sha256"]):
        raise CaptureError(Where(file, line, _column(text, "tree_sha256")), "'tree_sha256' must be 64 hexadecimal digits")
    robot = obj.get("robot", {})
    if not isinstance(robot, dict) or not all(isinstance(k, str) for k in robot):
        raise CaptureError(Where(file, line, _column(text, "robot")),
                           "'robot' must be an object of the robot model's dotted fields")
    return Provenance(obj["tree"], obj["tree_sha256"], obj["rowpilot"], robot)


def _from_object(obj: Any, text: str, file: str, line: int) -> CaptureTick:
    # The fast path takes a good line in a few set and type tests; any doubt goes to _diagnose.
    try:
        if type(obj) is dict:
            lidar, flags, faults = obj["lidar"], obj.get("flags", _NONE), obj.get("faults", _NONE)
            t, clock, protocol = obj.get("t"), obj.get("clock"), obj.get("protocol", "ascii")
            resolved, call = obj.get("resolved", False), obj.get("help")
            if (type(lidar) is str and type(flags) is list and _FLAG_SET.issuperset(flags)
                    and type(faults) is list and _FAULT_SET.issuperset(faults) and protocol in _PROTOCOLS
                    and (t is None or type(t) in _NUMBERS) and (clock is None or type(clock) in _NUMBERS)
                    and type(resolved) is bool and (call is None or type(call) is dict)):
                tick = _tick(lidar.encode("latin-1"), frozenset(flags), t, None if clock is None else float(clock),
                             frozenset(faults), protocol)
                if resolved or call is not None:
                    tick.__dict__.update(resolved=resolved, help=call)
                return tick
    except (KeyError, TypeError, UnicodeEncodeError):  # a missing key, an unhashable list item, a char above U+00FF
        pass
    _diagnose(obj, text, file, line)
    raise CaptureError(Where(file, line, 1), "not a capture line")  # _diagnose names every case above


def _diagnose(obj: Any, text: str, file: str, line: int) -> None:
    """Raise the error that says what is wrong with a line the fast path refused."""

    def bad(key: str | None, message: str) -> CaptureError:
        return CaptureError(Where(file, line, _column(text, key)), message)

    if not isinstance(obj, dict):
        raise bad(None, f"a capture line is a JSON object, not {_json_type(obj)}")
    if "lidar" not in obj:
        raise bad(None, "no 'lidar' key (the bytes of the tick; \"\" when none)")
    lidar = obj["lidar"]
    if not isinstance(lidar, str):
        raise bad("lidar", f"'lidar' must be a string, not {_json_type(lidar)}")
    try:
        lidar.encode("latin-1")
    except UnicodeEncodeError:
        raise bad("lidar", "'lidar' holds a character above U+00FF; bytes are Latin-1") from None
    flags = obj.get("flags", [])
    if not isinstance(flags, list) or not all(isinstance(f, str) for f in flags):
        raise bad("flags", "'flags' must be a list of flag names")
    unknown = [f for f in flags if f not in FLAG_NAMES]
    if unknown:
        raise bad("flags", f"unknown flag {unknown[0]!r}; flags are {', '.join(FLAG_NAMES)}")
    for key in ("t", "clock"):
        value = obj.get(key)
        if value is not None and not _is_number(value):
            raise bad(key, f"'{key}' must be a number, not {_json_type(value)}")
    faults = obj.get("faults", [])
    if not isinstance(faults, list) or not all(isinstance(f, str) and f in _FAULT_SET for f in faults):
        raise bad("faults", "'faults' must be a list of /faults/ keys")
    protocol = obj.get("protocol", "ascii")
    if not isinstance(protocol, str) or protocol not in _PROTOCOLS:
        raise bad("protocol", f"'protocol' must be ascii or rplidar, not {json.dumps(protocol)[:40]}")
    if not isinstance(obj.get("resolved", False), bool):
        raise bad("resolved", f"'resolved' must be true or false, not {_json_type(obj['resolved'])}")
    if obj.get("help") is not None and not isinstance(obj["help"], dict):
        raise bad("help", f"'help' must be an object (the call for help raised or cleared), not {_json_type(obj['help'])}")


def _json_type(v: Any) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, (int, float)):
        return "a number"
    if isinstance(v, str):
        return "a string"
    return "a list" if isinstance(v, list) else "an object"


class CaptureReader:
    """The ticks of a capture, one line at a time: memory stays flat with its length.

    ``path`` is a file, a FIFO, or ``-`` for standard input. Each line is
    checked as it is read (:func:`parse_line`) and against the lines before
    it: the ``clock`` never goes backwards and is on every line or none, and
    the ``protocol`` never changes. The first bad line raises
    :class:`CaptureError`. A last line cut short (no newline at the end, and
    not whole JSON: a writer killed mid-line) ends the ticks instead, and
    :attr:`torn` says so in one line. Blank lines are skipped.

    :attr:`provenance` is the tree the first line names (None if it names
    none); :attr:`reloads` lists ``(tick index, Provenance)`` for each later
    line naming another (a hot reload during the recording).
    """

    def __init__(self, path: str | Path) -> None:
        self.path = path
        self.torn: str | None = None
        self.ticks = 0
        self.provenance: Provenance | None = None
        self.reloads: list[tuple[int, Provenance]] = []

    @property
    def name(self) -> str:
        return "<stdin>" if str(self.path) == "-" else str(self.path)

    @property
    def streamed(self) -> bool:
        """True for standard input, a pipe or a FIFO: they can be read once only, as they come."""
        if str(self.path) == "-":
            return True
        try:
            return not stat.S_ISREG(os.stat(self.path).st_mode)
        except OSError:
            return False  # the open reports it

    def _open(self) -> IO[bytes]:
        if str(self.path) == "-":
            return open(sys.stdin.fileno(), "rb", closefd=False)
        try:
            return open(self.path, "rb")
        except FileNotFoundError:
            raise CaptureError(Where(str(self.path), 1, 1), "no such capture") from None
        except OSError as exc:
            raise CaptureError(Where(str(self.path), 1, 1), f"cannot read: {exc.strerror}") from None

    def __iter__(self) -> Iterator[CaptureTick]:
        file = self.name
        self.torn, self.ticks = None, 0
        self.provenance, self.reloads = None, []
        first: CaptureTick | None = None
        last_clock = -math.inf
        with self._open() as fh:
            n = 0
            readline = fh.readline
            while True:
                try:
                    raw = readline(MAX_LINE_BYTES + 1)
                except OSError as exc:
                    raise CaptureError(Where(file, n + 1, 1), f"cannot read: {exc.strerror}") from None
                if not raw:
                    return
                n += 1
                whole = raw.endswith(b"\n")
                if len(raw) > MAX_LINE_BYTES:
                    raise CaptureError(Where(file, n, 1), f"a line longer than {MAX_LINE_BYTES} bytes")
                try:
                    text = raw.decode("utf-8")
                except UnicodeDecodeError as exc:
                    if not whole:
                        self._tear(file, n, "not UTF-8")
                        return
                    raise CaptureError(Where(file, n, exc.start + 1), f"not UTF-8 text ({exc.reason})") from None
                if text.isspace():  # a blank line (what strip() would empty, without the copy)
                    continue
                text = text.rstrip("\r\n")
                try:
                    tick = _shaped(text)
                    if tick is None:  # another shape: the strict way, which also finds the tree keys
                        obj = _decode(text, file, n)
                        tick = _from_object(obj, text, file, n)
                        if any(k in obj for k in _PROVENANCE_KEYS):
                            made = _provenance(obj, text, file, n)
                            if first is None:
                                self.provenance = made
                            elif made != (self.reloads[-1][1] if self.reloads else self.provenance):
                                self.reloads.append((self.ticks, made))
                except CaptureError as exc:
                    if exc.torn and not whole:
                        self._tear(file, n, exc.message)
                        return
                    raise
                if first is None:
                    first = tick
                else:
                    if (tick.clock is None) != (first.clock is None):
                        raise CaptureError(Where(file, n, _column(text, "clock") if tick.clock is not None else 1),
                                           "'clock' must be on every line or on none (line 1 " +
                                           ("has" if first.clock is not None else "has not") + " one)")
                    if tick.protocol != first.protocol:
                        raise CaptureError(Where(file, n, _column(text, "protocol")),
                                           f"'protocol' changed from {first.protocol} to {tick.protocol}")
                if tick.clock is not None:
                    if tick.clock < last_clock:
                        raise CaptureError(Where(file, n, _column(text, "clock")),
                                           f"'clock' goes backwards: {tick.clock!r} after {last_clock!r}")
                    last_clock = tick.clock
                self.ticks += 1
                yield tick

    def _tear(self, file: str, line: int, why: str) -> None:
        # ``why`` is the decoder's complaint; a cut line has no better one to give.
        self.torn = (f"{file}:{line}: warning: the last line is cut short, as a writer killed mid-line "
                     f"leaves it; replaying the {self.ticks} ticks before it")

    def check(self) -> int:
        """Read the whole capture once, checking every line; the number of ticks."""
        for _ in self:
            pass
        return self.ticks


def read_capture(path: str | Path) -> list[CaptureTick]:
    """Every tick of a capture in a list (small captures and tests; replay streams a CaptureReader)."""
    return list(CaptureReader(path))


class LineFile:
    """A text file written in whole lines, flushed at least every ``flush_every`` s of wall time.

    Lines wait in memory and go to the file in one ``os.write`` of whole lines,
    so a process killed at any moment (SIGKILL, power to the host cut) leaves
    a file that ends on a whole line and lacks at most the lines of the last
    ``flush_every`` s. Python's own buffering would flush 8 KB blocks that end
    mid-line. The flush is timed by the wall clock even in the simulator: it
    bounds what a kill loses, not what the run decides.
    """

    def __init__(self, path: str | Path, flush_every: float = 0.1, clock: Callable[[], float] = time.monotonic) -> None:
        self.name = str(path)
        self.fd: int | None = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o666)
        self.flush_every = flush_every
        self.clock = clock
        self._pending: list[str] = []
        self._flushed = clock()

    def write(self, text: str) -> int:
        """Queue ``text``, whole lines ending in a newline; flush when the last flush is ``flush_every`` old.

        Returns ``len(text)``, as a text file's ``write`` does (it stands in for one: ``IO[str]``)."""
        self._pending.append(text)
        # Only after a newline: a writer that sends a line in parts (json.dump, then "\n") must never be
        # flushed between them, or a kill leaves half a line.
        if text.endswith("\n") and self.clock() - self._flushed >= self.flush_every:
            self.flush()
        return len(text)

    def flush(self) -> None:
        self._flushed = self.clock()
        if not self._pending or self.fd is None:
            return
        data = memoryview("".join(self._pending).encode("utf-8"))
        self._pending.clear()
        while data:  # a regular file takes it all at once; a full disk or a pipe may take part
            data = data[os.write(self.fd, data):]

    def close(self) -> None:
        if self.fd is None:
            return
        try:
            self.flush()
        finally:
            os.close(self.fd)
            self.fd = None

    def __enter__(self) -> "LineFile":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class CaptureWriter:
    """Writes one capture line per tick; :meth:`stamp` names the tree on the next line."""

    def __init__(self, out: IO[str] | LineFile, provenance: Provenance | None = None) -> None:
        self.out = out
        self._stamp = provenance
        self._stamp_in = 0  # lines to write before the stamped one

    def stamp(self, provenance: Provenance, after: int = 0) -> None:
        """Name this tree on the next line, or ``after`` lines later.

        At the start of a run ``after`` is 0; a hot reload swaps the tree after
        a tick, before that tick's line is written, so it gives 1: the line of
        the new tree's first tick names it.
        """
        self._stamp, self._stamp_in = provenance, after

    def write(self, tick: CaptureTick) -> None:
        if self._stamp is None or self._stamp_in:
            self._stamp_in = max(self._stamp_in - 1, 0)
            self.out.write(tick.to_json() + "\n")
            return
        stamp, self._stamp = self._stamp, None
        self.out.write(tick.to_json(stamp) + "\n")


class CapturePlayer:
    """The LIDAR, flag and clock sources of a capture, advanced one tick at a time.

    ``ticks`` is any iterable, read once and in order (a :class:`CaptureReader`
    streams the file); the first tick decides the protocol and whether a
    clock is bound.
    """

    def __init__(self, ticks: Iterable[CaptureTick], read_ahead: int = 1) -> None:
        self._rest = iter(ticks)
        self._first = next(self._rest, None)
        self.index = -1
        self.current = CaptureTick(b"")
        #: Ticks taken from ``ticks`` at a time. Reading a batch, then ticking it, keeps the reader's code and
        #: the tree's apart (replay goes an eighth faster at 64); a paced replay reads one at a time.
        self.read_ahead = read_ahead

    @property
    def protocol(self) -> str:
        return self._first.protocol if self._first is not None else self.current.protocol

    @property
    def has_clock(self) -> bool:
        tick = self._first if self._first is not None else self.current
        return tick.clock is not None

    def __iter__(self) -> Iterator[CaptureTick]:
        if self._first is not None and self.index < 0:
            yield self._advance(self._first)
        for tick in self._rest if self.read_ahead <= 1 else _batched(self._rest, self.read_ahead):
            yield self._advance(tick)

    def _advance(self, tick: CaptureTick) -> CaptureTick:
        self.index += 1
        self.current = tick
        return tick

    # ByteSource
    def read(self) -> bytes:
        return self.current.lidar

    def clock(self) -> float:
        c = self.current.clock
        return 0.0 if c is None else c

    def bindings(self) -> dict[str, Any]:
        out: dict[str, Any] = {"lidar": self, "flags": _FlagsOf(self)}
        if self.has_clock:
            out["clock"] = self.clock
        return out


def _batched(ticks: Iterator[CaptureTick], n: int) -> Iterator[CaptureTick]:
    """``ticks``, read ``n`` at a time; a reading error comes after the ticks read before it, as unbatched."""
    while True:
        batch: list[CaptureTick] = []
        error: Exception | None = None
        try:
            for tick in ticks:
                batch.append(tick)
                if len(batch) == n:
                    break
        except Exception as exc:  # a bad line: play the ticks before it first
            error = exc
        if not batch and error is None:
            return
        yield from batch
        if error is not None:
            raise error


class _FlagsOf:
    def __init__(self, player: CapturePlayer) -> None:
        self.player = player

    def read(self) -> frozenset[str]:
        return self.player.current.flags


def write_trace(lines: Iterable[dict[str, Any]], out: IO[str]) -> None:
    for line in lines:
        out.write(json.dumps(line) + "\n")
