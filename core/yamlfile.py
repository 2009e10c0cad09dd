"""YAML files whose every value remembers where it was written, for ``file:line:col`` errors.

PyYAML's composer already records a mark on every node; this loader keeps
them on the constructed mappings and lists (``where(key)``/``where_item(i)``)
and refuses duplicate keys, which PyYAML would silently let the last one win.
Tree files and field files both load through here.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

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


def load(path: str | Path, display: str | None = None) -> Any:
    """Load one YAML document from ``path``; every problem is a :class:`FileError`.

    ``display`` is the name errors use for the file (default: the path as given).
    """
    name = display or str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FileError(Where(name, 1, 1), "no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise FileError(Where(name, 1, 1), f"cannot read: {exc}") from None
    return loads(text, name)


def loads(text: str, name: str) -> Any:
    """Load one YAML document from ``text``, errors naming ``name`` as the file (a generated field, say)."""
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
