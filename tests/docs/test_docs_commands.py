"""Every code block of the README and the docs pages runs, or is checked for what it claims.

Each page is one test: its blocks, in order, in a fresh copy of the repository's files (as a clone
has them, without what builds leave), with this environment's ``rowpilot`` first on PATH and
``.venv`` pointing at it, so ``rowpilot ...`` and ``.venv/bin/rowpilot ...`` both run what is
installed. What a block's ``docs-test`` comment means: tests/support/doc_blocks.py. A page with slow
blocks runs without them in the fast set and whole in the slow set.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from tests.support.doc_blocks import REPO, SNIPPET, Block, blocks, indented_commands, pages, problem

BLOCK_TIMEOUT_S = 900
PAGES = pages()


def _id(page: Path) -> str:
    return str(page.relative_to(REPO))


# What a fresh clone has, less what builds and runs leave behind (a wheel built in the folder must not
# reach back into the checkout: a pure build deletes rowpilot/compiled.json where it runs).
LEFT_BEHIND = shutil.ignore_patterns(".git", ".venv", "build", "dist", "site", "*.egg-info", "__pycache__", "*.so",
                                     "compiled.json", "sweep-*", ".hypothesis", ".pytest_cache", ".import_linter_cache")


def _workspace(tmp_path: Path) -> tuple[Path, dict[str, str]]:
    work = tmp_path / "work"
    shutil.copytree(REPO, work, ignore=LEFT_BEHIND, symlinks=True)
    (work / ".venv").symlink_to(Path(sys.prefix))
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env.pop("PYTHONPATH", None)
    env["MPLBACKEND"] = "Agg"
    return work, env


def _run_page(page: Path, tmp_path: Path, with_slow: bool) -> int:
    assert not indented_commands(page), "commands in indented blocks, where no test runs them:\n" + "\n".join(
        indented_commands(page))
    work, env = _workspace(tmp_path)
    ran = 0
    last_output: str | None = None
    for block in blocks(page):
        why = problem(block)
        assert why is None, why
        notes = block.notes
        if block.slow and not with_slow:
            last_output = None
            continue
        if not notes and SNIPPET.fullmatch(block.text.strip()):
            included = REPO / block.text.strip().split('"')[1]
            assert included.is_file(), f"{block.where}: includes {included}, which is not there"
        elif "file" in notes:
            target = work / notes["file"]
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(block.text, encoding="utf-8")
        elif "in" in notes:
            text = (work / notes["in"]).read_text(encoding="utf-8")
            assert block.text.strip("\n") in text, f"{block.where}: not in {notes['in']} as the page shows it"
        elif "output" in notes:
            assert last_output is not None, f"{block.where}: an output block with no command block before it"
            assert last_output.rstrip() == block.text.rstrip(), f"{block.where}: the command printed\n{last_output}"
        elif "synopsis" in notes:
            _check_synopsis(block, env)
        elif "ci" in notes or "ci-installs" in notes:
            _check_ci(block)
        elif block.lang in ("bash", "sh"):
            last_output = _run(block, ["bash", "-euo", "pipefail", "-c", block.text], work, env)
            ran += 1
        elif block.lang == "python":
            script = tmp_path / f"block_{block.line}.py"
            script.write_text(block.text, encoding="utf-8")
            last_output = _run(block, [sys.executable, str(script)], work, env)
            ran += 1
        else:
            pytest.fail(f"{block.where}: docs-test {notes} does not apply to a ```{block.lang} block")
    return ran


def _run(block: Block, argv: list[str], work: Path, env: dict[str, str]) -> str:
    want = int(block.notes.get("exit", "0"))
    # A session of its own, so what the block started in the background ends with it.
    proc = subprocess.Popen(argv, cwd=work, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            stdin=subprocess.DEVNULL, start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=BLOCK_TIMEOUT_S)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
    output = stdout + stderr
    assert proc.returncode == want, (f"{block.where}: exit status {proc.returncode}, the page says {want}\n"
                                     f"$ {block.text}\n{output[-4000:]}")
    assert "Traceback (most recent call last)" not in stderr, f"{block.where}: a traceback\n{stderr[-4000:]}"
    return output


def _check_synopsis(block: Block, env: dict[str, str]) -> None:
    words = block.text.split()
    assert words[:1] == ["rowpilot"], f"{block.where}: a synopsis is of a rowpilot command"
    command = [w for w in words[1:3] if re.fullmatch(r"[a-z]+", w)]
    helped = subprocess.run(["rowpilot", *command, "--help"], capture_output=True, text=True, env=env, timeout=60)
    assert helped.returncode == 0, helped.stderr
    for option in sorted(set(re.findall(r"(--[a-z][a-z0-9-]*)", block.text))):
        assert re.search(rf"(?<![\w-]){re.escape(option)}(?![\w-])", helped.stdout), \
            f"{block.where}: `rowpilot {' '.join(command)} --help` has no {option}"


def _check_ci(block: Block) -> None:
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8")
    if "ci-installs" in block.notes:
        package = block.notes["ci-installs"]
        installs = re.search(r"apt-get[^\n]* install ", ci) and re.search(rf"(?<![\w-]){re.escape(package)}(?![\w-])", ci)
        assert installs, f"{block.where}: .ci/run does not install {package}"
        return
    for line in block.text.strip().splitlines():
        assert line.strip() in ci, f"{block.where}: .ci/run does not run `{line.strip()}` as the page writes it"


#: A page that says this (an HTML comment anywhere in it) runs whole in the slow set only: a walk-through of
#: end-to-end runs (sweeps, whole simulations) that would otherwise run twice, its fast blocks in the fast set
#: and every block again in the slow one.
SLOW_PAGE = "<!-- docs-test-page: slow -->"


def _has_slow(page: Path) -> bool:
    return any(b.slow for b in blocks(page))


def _page_is_slow(page: Path) -> bool:
    return SLOW_PAGE in page.read_text(encoding="utf-8")


def _timed(page: Path) -> list[pytest.MarkDecorator]:
    return [pytest.mark.wallclock] if any("wallclock" in b.notes for b in blocks(page)) else []


def _page(page: Path) -> object:
    return pytest.param(page, id=_id(page), marks=[pytest.mark.slow, *_timed(page)] if _page_is_slow(page) else [])


@pytest.mark.parametrize("page", [_page(p) for p in PAGES])
def test_every_block_of_the_page_runs_or_holds(page: Path, tmp_path: Path) -> None:
    _run_page(page, tmp_path, with_slow=_page_is_slow(page))


@pytest.mark.slow
@pytest.mark.parametrize("page", [pytest.param(p, id=_id(p), marks=_timed(p)) for p in PAGES
                                  if _has_slow(p) and not _page_is_slow(p)])
def test_every_block_of_the_page_runs_with_its_slow_ones(page: Path, tmp_path: Path) -> None:
    _run_page(page, tmp_path, with_slow=True)


def test_a_block_that_says_nothing_of_itself_is_an_error(tmp_path: Path) -> None:
    page = REPO / "docs" / "_probe.md"
    block = Block(page, 3, "yaml", "a: 1\n")
    assert problem(block) and "docs-test" in problem(block)
    assert problem(Block(page, 3, "bash", "true\n")) is None


INLINE = re.compile(r"`(?:\.venv/bin/)?(rowpilot(?: [^`]*)?)`")


def test_every_inline_rowpilot_command_names_a_command_and_options_it_has() -> None:
    """Commands in prose (`rowpilot sim --tree T --metrics`) are not run, but each names a real command and
    only options its ``--help`` lists, so a renamed option or command shows."""
    helps: dict[tuple[str, ...], str] = {}
    commands = set(re.findall(r"^    ([a-z]+) ", _help(()), re.M))
    assert {"sim", "run", "replay", "validate", "sweep"} <= commands
    wrong = []
    for page in PAGES:
        for text in INLINE.findall(page.read_text(encoding="utf-8")):
            words = text.split()
            if len(words) > 1 and words[1].endswith(":"):
                continue  # output quoted in prose ("rowpilot build: ...")
            command = tuple(w for w in words[1:3] if re.fullmatch(r"[a-z]+", w) and (w in commands or w == "serve"))
            if len(words) > 1 and re.fullmatch(r"[a-z]+", words[1]) and words[1] not in commands:
                wrong.append(f"{_id(page)}: `{text}`: no command {words[1]!r}")
                continue
            if command not in helps:
                helps[command] = _help(command)
            for option in set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", text)):
                if not re.search(rf"(?<![\w-]){re.escape(option)}(?![\w-])", helps[command]):
                    wrong.append(f"{_id(page)}: `{text}`: `rowpilot {' '.join(command)}` has no {option}")
    assert not wrong, "\n".join(wrong)


def _help(command: tuple[str, ...]) -> str:
    """What ``rowpilot COMMAND --help`` prints: the command's own parser, in this process (a process per command
    took 9 s of the fast set)."""
    from rowpilot.app.cli import build_parser

    argv = [*command, "--help"]
    out = io.StringIO()
    with contextlib.redirect_stdout(out), pytest.raises(SystemExit):
        build_parser(argv).parse_args(argv)
    return out.getvalue()


def _workspace_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    return env


def test_a_page_marked_slow_runs_whole_in_the_slow_set_only() -> None:
    slow = [p for p in PAGES if _page_is_slow(p)]
    assert REPO / "docs" / "mujoco.md" in slow
    for page in PAGES:
        names = {m.name for m in _page(page).marks}  # type: ignore[attr-defined]
        assert ("slow" in names) == (page in slow), page
    assert "<!-- docs-test-page: slow -->" not in (REPO / "docs" / "getting-started.md").read_text()
