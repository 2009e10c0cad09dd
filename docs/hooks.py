"""MkDocs hook: the reference tables generated from the code at build time, never copied by hand.

A page holds a marker, ``<!-- generated: NAME -->``, alone on a line; the build replaces it with
what :data:`GENERATORS` makes of the installed rowpilot: ``keys`` is ``rowpilot keys``' table
(core/keys.py), ``leaves`` a section per registered leaf type (trees/registry.py: its summary,
its docstring, its ports and their default keys, its parameters with their types and defaults).
An unknown marker fails the build.
"""

from __future__ import annotations

import inspect
import re
import textwrap
from typing import Any, Callable

MARKER = re.compile(r"^<!-- generated: ([\w-]+) -->$", re.M)


def keys_table() -> str:
    from rowpilot.core import keys

    return keys.markdown_table()


def _type_name(annotation: Any) -> str:
    if annotation is inspect.Parameter.empty:
        return ""
    name = getattr(annotation, "__name__", None)
    text = name if isinstance(name, str) and "[" not in str(annotation) else str(annotation)
    return re.sub(r"\b(?:\w+\.)+(\w+)", r"\1", text)  # rowpilot.core.values.FlagName -> FlagName


def _cell(text: str) -> str:
    return " ".join(text.split()).replace("``", "`").replace("|", "\\|")


def _body(doc: str) -> str:
    """The docstring after its summary line, without its ``Args:`` section (the parameter table has it)."""
    rest = textwrap.dedent("\n".join(doc.strip().splitlines()[1:])).strip()
    rest = re.split(r"^Args:\s*$", rest, maxsplit=1, flags=re.M)[0].strip()
    return rest.replace("``", "`")


def leaves_reference() -> str:
    from rowpilot.trees.registry import REQUIRED, builtin_leaf_types

    out: list[str] = []
    for name, leaf in sorted(builtin_leaf_types().items()):
        out += [f"## `{name}`", "", leaf.summary.replace("``", "`") or "(no docstring)", ""]
        body = _body(leaf.doc)
        if body:
            out += [body, ""]
        if leaf.ports:
            out += ["| port | default key | access |", "|---|---|---|"]
            out += [f"| `{p}` | `{k}` | {leaf.port_access.get(p, '')} |" for p, k in leaf.ports.items()]
            out.append("")
        if leaf.params:
            out += ["| parameter | type | default | meaning |", "|---|---|---|---|"]
            for p in leaf.params.values():
                default = "required" if p.default is REQUIRED else f"`{p.default!r}`"
                out.append(f"| `{p.name}` | {_cell(_type_name(p.annotation))} | {_cell(default)} | {_cell(p.doc)} |")
            out.append("")
    return "\n".join(out)


GENERATORS: dict[str, Callable[[], str]] = {"keys": keys_table, "leaves": leaves_reference}


def expand(markdown: str) -> str:
    def one(match: re.Match[str]) -> str:
        name = match.group(1)
        if name not in GENERATORS:
            raise KeyError(f"docs: no generator for <!-- generated: {name} --> (known: {', '.join(GENERATORS)})")
        return GENERATORS[name]()

    return MARKER.sub(one, markdown)


def on_page_markdown(markdown: str, **_: Any) -> str:
    return expand(markdown)
