"""The code blocks of the README and the docs pages, and what each one claims (tests/docs/).

A block is a fenced block (```LANG ... ```). The line right before its fence may say what the
block is, as an HTML comment (invisible on the site and on GitHub)::

    <!-- docs-test: WORD [ARGUMENT] [; WORD [ARGUMENT] ...] -->

- no comment on a ``bash`` block: run it (``bash -euo pipefail``) in the page's folder; it must
  exit 0. ``exit N``: it must exit N. ``slow``: run only in the slow set; ``wallclock`` (with
  ``slow``): it runs against real time (pseudo-terminals), so the page's slow test is a wall-clock one.
- ``file PATH``: write the block to PATH in the page's folder (a ``python`` or ``yaml`` file the
  commands after it use).
- ``in PATH``: the block's lines appear, in order and together, in PATH (in the page's folder, after
  the blocks before it ran; the folder holds a copy of the repository's files).
- ``output``: the block is what the command block before it printed (stdout then stderr), exactly.
- ``synopsis``: a ``rowpilot ...`` usage line: every ``--option`` in it is one ``--help`` lists.
- ``ci``: the block's commands are what CI runs: each line is in ``.ci/run`` as it is written.
- ``ci-installs PACKAGE``: a system package set-up line; ``.ci/run`` installs PACKAGE.
- a ``python`` block with no comment: run it as a script in the page's folder.
- a block that is only ``--8<-- "PATH"`` shows a shipped file: the site build includes it (and fails
  when it is missing), so it is the file itself.

Any other block (a ``yaml`` or ``text`` block with no comment, say) is an error: the docs say
what every block is, so none escapes a test.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
FENCE = re.compile(r"^(?P<indent> *)(?P<fence>```+)(?P<lang>[\w+-]*)[^\n]*$")
NOTE = re.compile(r"^\s*<!-- docs-test: (?P<words>.*?) -->\s*$")
RUNNABLE = {"bash", "sh", "python"}
SNIPPET = re.compile(r'--8<-- "[^"]+"')
WORDS = {"exit", "slow", "wallclock", "file", "in", "output", "synopsis", "ci", "ci-installs"}


@dataclass
class Block:
    page: Path
    line: int  # 1-based line of the opening fence
    lang: str
    text: str
    notes: dict[str, str] = field(default_factory=dict)

    @property
    def where(self) -> str:
        return f"{self.page.relative_to(REPO)}:{self.line}"

    @property
    def slow(self) -> bool:
        return "slow" in self.notes


def pages() -> list[Path]:
    """The README and every page of the site."""
    return [REPO / "README.md", *sorted((REPO / "docs").rglob("*.md"))]


def blocks(page: Path) -> list[Block]:
    lines = page.read_text(encoding="utf-8").split("\n")
    out: list[Block] = []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, fence = len(m["indent"]), m["fence"]
        body: list[str] = []
        j = i + 1
        while j < len(lines) and not lines[j].strip().startswith(fence):
            body.append(lines[j][indent:] if lines[j][:indent].strip() == "" else lines[j])
            j += 1
        notes: dict[str, str] = {}
        note = NOTE.match(lines[i - 1]) if i > 0 else None
        if note:
            for part in note["words"].split(";"):
                word, _, arg = part.strip().partition(" ")
                if word not in WORDS:
                    raise ValueError(f"{page.relative_to(REPO)}:{i}: unknown docs-test word {word!r} (known: {', '.join(sorted(WORDS))})")
                notes[word] = arg.strip()
        out.append(Block(page, i + 1, m["lang"], "\n".join(body) + "\n", notes))
        i = j + 1
    return out


def indented_commands(page: Path) -> list[str]:
    """``rowpilot`` commands in indented code blocks, outside fences: every command goes in a fence, where
    the docs' tests see it."""
    found, fence = [], False
    lines = page.read_text(encoding="utf-8").split("\n")
    for i, line in enumerate(lines):
        if FENCE.match(line):
            fence = not fence
        elif not fence and re.match(r"^    (\.venv/bin/)?rowpilot ", line) and (i == 0 or not lines[i - 1].strip()):
            found.append(f"{page.relative_to(REPO)}:{i + 1}: {line.strip()}")
    return found


def problem(block: Block) -> str | None:
    """Why a block cannot be tested as it is written, or None."""
    if block.notes:
        return None
    if block.lang in RUNNABLE or SNIPPET.fullmatch(block.text.strip()):
        return None  # run, or a shipped file the site build includes (pymdownx.snippets, check_paths)
    return f"{block.where}: a ```{block.lang or '(no language)'} block that says nothing of what it is: give it a docs-test comment"
