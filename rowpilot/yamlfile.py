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


def _loader_for(file: str) -> type[yaml.SafeLoader]:
    class Loader(yaml.SafeLoader):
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
    try:
        data = yaml.load(text, Loader=_loader_for(name))  # noqa: S506 - a SafeLoader subclass
    except FileError:
        raise
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = Where(name, mark.line + 1, mark.column + 1) if mark else Where(name, 1, 1)
        raise FileError(where, f"YAML syntax: {exc.problem or exc.context}") from None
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
