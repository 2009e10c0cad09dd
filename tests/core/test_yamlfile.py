"""core/yamlfile.py: hostile or broken YAML gives one file:line:col line, quickly, never a traceback."""

from __future__ import annotations

import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.trees import load_tree
from rowpilot.core.yamlfile import MAX_NODES, FileError, load

# Nine levels of ten aliases each: under 600 bytes that would expand to 10^9 nodes.
BOMB = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]\n" for i in range(1, 9)
) + "tree: {leaf: Success, name: *a8}\n"


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "rowpilot", *args], capture_output=True, text=True, timeout=60)


def one_error_line(result: subprocess.CompletedProcess) -> str:
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    return lines[0]


@pytest.mark.wallclock  # refused within 1 s of wall time
def test_an_alias_bomb_is_refused_before_it_is_built(tmp_path: Path) -> None:
    p = tmp_path / "bomb.yaml"
    p.write_text(BOMB)
    assert len(BOMB) < 600
    start = time.perf_counter()
    with pytest.raises(FileError) as info:
        load(p)
    assert time.perf_counter() - start < 1.0
    assert re.search(rf"bomb\.yaml:5:\d+: the file expands to more than {MAX_NODES:,} YAML nodes", str(info.value))
    line = one_error_line(run_cli("validate", str(p)))
    assert "expands to more than" in line


def test_aliases_within_the_limit_still_load(tmp_path: Path) -> None:
    p = tmp_path / "ok.yaml"
    p.write_text("flags: &f [basketFull, batteryLow]\ntree: {leaf: AnyFlag, flags: *f}\n")
    assert load(p)["tree"]["flags"] == ["basketFull", "batteryLow"]


@pytest.mark.parametrize("text", [
    "tree: " + "[" * 10_000 + "]" * 10_000 + "\n",
    # (600 levels of block indentation: deep enough, and within a tree file's size bound)
    "tree:\n" + "".join("  " * i + f"  k{i}:\n" for i in range(600)),
    "tree:\n" + "".join("  " * i + "  inverter: X\n" + "  " * i + "  child:\n" for i in range(600)),
], ids=["flow", "block", "decorators"])
def test_nesting_of_any_depth_is_one_line(tmp_path: Path, text: str) -> None:
    p = tmp_path / "deep.yaml"
    p.write_text(text)
    line = one_error_line(run_cli("validate", str(p)))
    assert re.match(rf"{re.escape(str(p))}:\d+:\d+: nested more than 100 levels deep", line), line


def test_an_include_that_is_not_a_tree_file_is_named_never_quoted(tmp_path: Path) -> None:
    secret = tmp_path / "secrets.yaml"
    secret.write_text("password: hunter2\napi_token: 'abc:def: [unclosed'\n")
    notyaml = tmp_path / "notes.yaml"
    notyaml.write_text("root:x:0:0:root:/root:/bin/bash\n\tdaemon: {[\n")
    for target in ("secrets.yaml", "notes.yaml"):
        tree = tmp_path / f"t_{target}"
        tree.write_text(f"tree:\n  subtree: {target}\n")
        line = one_error_line(run_cli("validate", str(tree)))
        assert re.search(rf"t_{target}:2:12: .*{target} is not a tree file", line), line
        for fragment in ("hunter2", "password", "api_token", "root:x", "daemon"):
            assert fragment not in line


def test_a_broken_included_tree_file_shows_its_own_error(tmp_path: Path) -> None:
    (tmp_path / "inner.yaml").write_text("tree:\n  sequence: [x\n")
    (tmp_path / "outer.yaml").write_text("tree:\n  subtree: inner.yaml\n")
    with pytest.raises(FileError, match=r"inner\.yaml:2:13: YAML syntax: the '\[' opened here is never closed"):
        load_tree(tmp_path / "outer.yaml")


def test_a_long_chain_of_includes_is_one_line(tmp_path: Path) -> None:
    for i in range(200):
        (tmp_path / f"f{i}.yaml").write_text(f"tree:\n  subtree: f{i + 1}.yaml\n")
    (tmp_path / "f200.yaml").write_text("tree: {leaf: Success}\n")
    line = one_error_line(run_cli("validate", str(tmp_path / "f0.yaml")))
    assert "includes nested more than 32 files deep" in line


SYNTAX = {
    "unclosed bracket": ("tree:\n  leaf: AnyFlag\n  flags: [basketFull, batteryLow\n  name: x\n",
                         r"t\.yaml:3:10: YAML syntax: the '\[' opened here is never closed"),
    "unclosed brace at the end": ("tree: {leaf: InRow\n",
                                  r"t\.yaml:1:7: YAML syntax: the '\{' opened here is never closed: the file ends first"),
    "unclosed quote": ('tree:\n  leaf: "InRow\n\n', r"t\.yaml:2:9: YAML syntax: the quote opened here is never closed"),
    "colon in a value": ("tree:\n  name: a: b\n", r"t\.yaml:2:10: YAML syntax: mapping values are not allowed here; "
                                                  r"a value with ': ' in it needs quotes"),
}


@pytest.mark.parametrize("case", list(SYNTAX))
def test_syntax_errors_point_where_the_problem_starts(tmp_path: Path, case: str) -> None:
    text, pattern = SYNTAX[case]
    p = tmp_path / "t.yaml"
    p.write_text(text)
    with pytest.raises(FileError) as info:
        load(p)
    assert re.search(pattern, str(info.value)), str(info.value)


def test_validate_exits_2_with_one_line_per_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good, bad = tmp_path / "good.yaml", tmp_path / "bad.yaml"
    good.write_text("tree: {leaf: Success}\n")
    bad.write_text("tree: [\n")
    assert main(["validate", str(good), str(bad)]) == 2
    out, err = capsys.readouterr()
    assert "good.yaml: ok" in out and len(err.strip().splitlines()) == 1


# -- bounded reads (issue 18: no unbounded read of any path) -------------------------------------------

def test_a_tree_file_over_the_size_bound_is_refused_unread_in_one_line(tmp_path: Path) -> None:
    from rowpilot.trees.loader import MAX_TREE_BYTES

    p = tmp_path / "huge.yaml"
    with p.open("w") as fh:  # a valid tree, padded with a comment past the bound
        fh.write("tree: {leaf: Success}\n")
        fh.write(("#" * 1023 + "\n") * (MAX_TREE_BYTES // 1024 + 1))
    line = one_error_line(run_cli("validate", str(p)))
    assert line == f"{p}:1:1: the file is {p.stat().st_size:,} bytes; a tree file may have at most {MAX_TREE_BYTES:,}"
    small = tmp_path / "small.yaml"
    small.write_text("tree: {leaf: Success}\n" + "#\n" * 1000)
    assert load_tree(small).root.name == "Success"


def test_a_tree_file_that_is_a_symlink_to_dev_zero_is_refused_at_once(tmp_path: Path) -> None:
    p = tmp_path / "zero.yaml"
    p.symlink_to("/dev/zero")
    start = time.perf_counter()
    with pytest.raises(FileError, match=r"zero\.yaml:1:1: cannot read: it is a device, FIFO or socket, not a regular file"):
        load_tree(p)
    assert time.perf_counter() - start < 1.0
    tree = tmp_path / "t.yaml"
    tree.write_text("tree:\n  subtree: zero.yaml\n")  # and as an include: not a tree file it can read
    assert one_error_line(run_cli("validate", str(tree))).startswith(f"{tree}:2:12: ")


def test_a_fifo_with_no_writer_is_refused_without_waiting(tmp_path: Path) -> None:
    import os

    p = tmp_path / "fifo.yaml"
    os.mkfifo(p)
    start = time.perf_counter()
    with pytest.raises(FileError, match="not a regular file"):
        load(p)
    assert time.perf_counter() - start < 1.0


def test_what_one_process_parsed_another_builds_from_without_reading_a_file(tmp_path: Path) -> None:
    import pickle

    from rowpilot.core.yamlfile import preloaded, recorded

    inner = tmp_path / "inner.yaml"
    inner.write_text("tree: {leaf: Success, name: Inner}\n")
    outer = tmp_path / "outer.yaml"
    outer.write_text("tree:\n  sequence: S\n  children:\n    - subtree: inner.yaml\n")
    with recorded() as files:
        load_tree(outer)
    assert sorted(Path(k).name for k in files) == ["inner.yaml", "outer.yaml"]
    files = pickle.loads(pickle.dumps(files))  # as it crosses from the reload process
    inner.write_text("tree: {leaf: Failure, name: Changed}\n")  # the disk changed since: not read again
    with preloaded(files):
        built = load_tree(outer)
    assert [c.name for c in built.root.children] == ["Inner"]
    assert load_tree(outer).root.children[0].name == "Changed"
    with preloaded({}), pytest.raises(FileError, match="was not among the files parsed"):
        load_tree(outer)
