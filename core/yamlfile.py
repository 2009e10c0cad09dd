"""YAML files whose every value remembers where it was written, for ``file:line:col`` errors.

PyYAML's composer already records a mark on every node; this loader keeps
them on the constructed mappings and lists (``where(key)``/``where_item(i)``)
and refuses duplicate keys, which PyYAML would silently let the last one win.
Tree files and field files both load through here.

Every read is bounded: a file is opened without waiting (a FIFO with no
writer does not block), refused unless it is a regular file (a symlink to
``/dev/zero`` is a device), and read only up to its bound (``max_bytes``;
:data:`MAX_FILE_BYTES` unless the caller gives its own, as the tree loader
does). :func:`recorded` and :func:`preloaded` let one process parse files
and another build from what it parsed (the hot reload parses in a child
process, so the control loop never waits for YAML).
"""

from __future__ import annotations

import contextvars
import hashlib
import os
import stat
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

import yaml


@dataclass(frozen=True)
class Where:
    file: str
    line: int  # 1-based
    col: int  # 1-based

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


class FileError(Exception):
    """An error in a user's file, reported as ``file:line:col: message`` (exit status 2)."""

    def __init__(self, where: Where, message: str) -> None:
        super().__init__(f"{where}: {message}")
        self.where = where
        self.message = message


class FileErrors(FileError):
    """Several errors in one file (or its includes), one ``file:line:col: message`` line each."""

    def __init__(self, errors: list[FileError]) -> None:
        Exception.__init__(self, "\n".join(str(e) for e in errors))
        self.errors = errors
        self.where = errors[0].where
        self.message = errors[0].message


#: Bounds on what one YAML file may expand to: a few hundred bytes of nested
#: aliases ("billion laughs") would otherwise build millions of nodes, and
#: PyYAML's composer recurses once per nesting level.
MAX_NODES = 100_000
MAX_DEPTH = 100
#: The most bytes any YAML file is read to (field files, sweep specs); tree files have their own, smaller bound.
MAX_FILE_BYTES = 16 << 20


class MarkedDict(dict):
    """A mapping that knows where it, each key and each value stood in the file."""

    where: Where
    key_where: dict[Any, Where]
    value_where: dict[Any, Where]

    def at(self, key: Any) -> Where:
        """Where the value of ``key`` stands (the mapping itself when the key is absent)."""
        return self.value_where.get(key, self.where)

    def key_at(self, key: Any) -> Where:
        return self.key_where.get(key, self.where)


class MarkedList(list):
    where: Where
    item_where: list[Where]

    def at(self, i: int) -> Where:
        return self.item_where[i] if i < len(self.item_where) else self.where


def _where(file: str, node: yaml.Node) -> Where:
    return Where(file, node.start_mark.line + 1, node.start_mark.column + 1)


# libyaml's parser when PyYAML was built with it (ten times faster; the marks and messages are the same kind).
_BASE: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _loader_for(file: str) -> type:
    class Loader(_BASE):  # type: ignore[misc, valid-type]
        pass

    def mapping(loader: yaml.SafeLoader, node: yaml.MappingNode) -> MarkedDict:
        out = MarkedDict()
        out.where = _where(file, node)
        out.key_where, out.value_where = {}, {}
        loader.flatten_mapping(node)
        for key_node, value_node in node.value:
            key = loader.construct_object(key_node, deep=True)
            try:
                hash(key)
            except TypeError:
                raise FileError(_where(file, key_node), "a mapping key must be a plain value") from None
            if key in out:
                raise FileError(_where(file, key_node), f"duplicate key {key!r} (first at line {out.key_where[key].line})")
            out[key] = loader.construct_object(value_node, deep=True)
            out.key_where[key] = _where(file, key_node)
            out.value_where[key] = _where(file, value_node)
        return out

    def sequence(loader: yaml.SafeLoader, node: yaml.SequenceNode) -> MarkedList:
        out = MarkedList(loader.construct_object(child, deep=True) for child in node.value)
        out.where = _where(file, node)
        out.item_where = [_where(file, child) for child in node.value]
        return out

    Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, mapping)
    Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, sequence)
    return Loader


def _check_bounds(text: str, file: str) -> None:
    """Refuse alias bombs and deep nesting before PyYAML composes (recursively) a single node.

    One pass over the parser's events (the parser is iterative): the nodes
    the document expands to, counting every alias as the size of its anchor,
    and the nesting depth.
    """
    total = 0
    sizes: dict[str, int] = {}
    stack: list[tuple[str | None, int]] = []
    for event in yaml.parse(text, Loader=_BASE):
        if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            stack.append((event.anchor, total))
            total += 1
            if len(stack) > MAX_DEPTH:
                raise FileError(Where(file, event.start_mark.line + 1, event.start_mark.column + 1),
                                f"nested more than {MAX_DEPTH} levels deep; a tree file needs far fewer")
        elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            anchor, start = stack.pop()
            if anchor is not None:
                sizes[anchor] = total - start
        elif isinstance(event, yaml.ScalarEvent):
            total += 1
            if event.anchor is not None:
                sizes[event.anchor] = 1
        elif isinstance(event, yaml.AliasEvent):
            total += sizes.get(event.anchor, 1)
        else:
            continue
        if total > MAX_NODES:
            raise FileError(Where(file, event.start_mark.line + 1, event.start_mark.column + 1),
                            f"the file expands to more than {MAX_NODES:,} YAML nodes here (aliases repeat what they "
                            "name); a tree file needs far fewer")


_OPENERS = {
    "while parsing a flow sequence": "the '[' opened here is never closed",
    "while parsing a flow mapping": "the '{' opened here is never closed",
    "while scanning a quoted scalar": "the quote opened here is never closed",
    "while scanning a block scalar": "the block text started here is malformed",
    "while scanning a simple key": "this key has no ':' after it",
}


def _syntax_error(exc: yaml.MarkedYAMLError, name: str, text: str) -> FileError:
    """Where a syntax problem starts, in words: an unclosed bracket at its opening, not at the file's end."""
    problem, context = exc.problem or "", exc.context or ""
    if "maximum nesting depth" in problem:  # libyaml's own limit, met while scanning ahead of our count
        mark = exc.problem_mark
        where = Where(name, mark.line + 1, mark.column + 1) if mark else Where(name, 1, 1)
        return FileError(where, f"nested more than {MAX_DEPTH} levels deep; a tree file needs far fewer")
    problem = problem.replace("but got '<stream end>'", "but the file ended").replace("'<stream end>'", "the end of the file")
    pm, cm = exc.problem_mark, exc.context_mark
    found = f"line {pm.line + 1}, column {pm.column + 1}" if pm else "the end"
    at_end = pm is None or not text[pm.index:].strip()
    if cm is not None and context in _OPENERS and (at_end or pm.line != cm.line):
        where = Where(name, cm.line + 1, cm.column + 1)
        if at_end:
            return FileError(where, f"YAML syntax: {_OPENERS[context]}: the file ends first")
        return FileError(where, f"YAML syntax: {_OPENERS[context]} ({problem} at {found})")
    mark = pm or cm
    where = Where(name, mark.line + 1, mark.column + 1) if mark else Where(name, 1, 1)
    text = problem or context
    if cm is not None and context.startswith("while parsing a flow"):
        text += f"; inside the {'[' if 'sequence' in context else '{'} opened at column {cm.column + 1}, quote a value holding ? : , [ ] {{ }}"
    if cm is not None and context and pm is not None and cm.line != pm.line:
        text += f" ({context} started at line {cm.line + 1}, column {cm.column + 1})"
    if "mapping values are not allowed" in problem:
        problem = text = "mapping values are not allowed here"
        text += "; a value with ': ' in it needs quotes, or the line is indented too far"
    return FileError(where, f"YAML syntax: {text}")


def read_bounded(path: str | Path, max_bytes: int, display: str | None = None, what: str = "a file") -> bytes:
    """The bytes of a regular file of at most ``max_bytes``; anything else is a one-line :class:`FileError`.

    Never blocks and never reads more than ``max_bytes + 1`` bytes: the file is
    opened non-blocking (a FIFO with no writer would wait for one), checked to
    be a regular file (a device such as ``/dev/zero`` never ends), and its size
    is checked before and while it is read (it may grow in between).
    """
    name = display or str(path)
    where = Where(name, 1, 1)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise FileError(where, "no such file") from None
    except OSError as exc:
        raise FileError(where, f"cannot read: {exc.strerror}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind = "a directory" if stat.S_ISDIR(info.st_mode) else "a device, FIFO or socket"
            raise FileError(where, f"cannot read: it is {kind}, not a regular file")
        if info.st_size > max_bytes:
            raise FileError(where, f"the file is {info.st_size:,} bytes; {what} may have at most {max_bytes:,}")
        chunks: list[bytes] = []
        total = 0
        while True:
            chunk = os.read(fd, min(1 << 20, max_bytes + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
            if total > max_bytes:  # it grew while read
                raise FileError(where, f"the file is more than {max_bytes:,} bytes; {what} may have at most {max_bytes:,}")
        return b"".join(chunks)
    except OSError as exc:
        raise FileError(where, f"cannot read: {exc.strerror}") from None
    finally:
        os.close(fd)


@dataclass(frozen=True)
class Parsed:
    """One file as :func:`load` read it: its content's SHA-256 and the document it held."""

    sha256: str
    data: Any


_RECORDING: contextvars.ContextVar[dict[str, Parsed] | None] = contextvars.ContextVar("yaml_recording", default=None)
_PRELOADED: contextvars.ContextVar[dict[str, Parsed] | None] = contextvars.ContextVar("yaml_preloaded", default=None)


def _key(path: str | Path) -> str:
    return os.path.realpath(path)


@contextmanager
def recorded() -> Iterator[dict[str, Parsed]]:
    """Within the block every file :func:`load` reads is recorded: real path -> :class:`Parsed` (picklable)."""
    files: dict[str, Parsed] = {}
    token = _RECORDING.set(files)
    try:
        yield files
    finally:
        _RECORDING.reset(token)


@contextmanager
def preloaded(files: dict[str, Parsed]) -> Iterator[None]:
    """Within the block :func:`load` returns the recorded documents and reads no file (one missing is an error)."""
    token = _PRELOADED.set(files)
    try:
        yield
    finally:
        _PRELOADED.reset(token)


def load(path: str | Path, display: str | None = None, max_bytes: int = MAX_FILE_BYTES, what: str = "a file") -> Any:
    """Load one YAML document from ``path``; every problem is a :class:`FileError`.

    ``display`` is the name errors use for the file (default: the path as given);
    a file over ``max_bytes`` is refused unread (``what`` names the kind of file
    in that error).
    """
    name = display or str(path)
    given = _PRELOADED.get()
    if given is not None:
        parsed = given.get(_key(path))
        if parsed is None:
            raise FileError(Where(name, 1, 1), "was not among the files parsed for this reload (changed meanwhile?)")
        return parsed.data
    raw = read_bounded(path, max_bytes, name, what)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FileError(Where(name, 1, 1), f"cannot read: {exc}") from None
    data = _parse(text, name)
    recording = _RECORDING.get()
    if recording is not None:
        recording[_key(path)] = Parsed(hashlib.sha256(raw).hexdigest(), data)
    return data


def loads(text: str, name: str) -> Any:
    """Load one YAML document from ``text``, errors naming ``name`` as the file (a generated field, say)."""
    return _parse(text, name)


def _parse(text: str, name: str) -> Any:
    try:
        _check_bounds(text, name)
        data = yaml.load(text, Loader=_loader_for(name))  # noqa: S506 - a SafeLoader subclass
    except FileError:
        raise
    except yaml.MarkedYAMLError as exc:
        raise _syntax_error(exc, name, text) from None
    except yaml.YAMLError as exc:
        raise FileError(Where(name, 1, 1), f"YAML: {exc}") from None
    if not isinstance(data, MarkedDict):
        raise FileError(Where(name, 1, 1), "the file must hold a YAML mapping")
    return data


def did_you_mean(word: str, choices: list[str] | set[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest choice, or ''."""
    import difflib

    close = difflib.get_close_matches(word, sorted(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""
