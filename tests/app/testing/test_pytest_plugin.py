"""The pytest plugin (an entry point of the package): ``python -m pytest`` collects and runs scenario files."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from .helpers import REPO

PASSING = """
scenario: the original goes home on goHomeRequest
tree: {repo}/trees/mission.yaml
world: {capture: {repo}/tests/data/conformance/noise.capture.jsonl}
expect:
  - within: 0 ticks
    after: goHomeRequest raised
    expect: module == GoHome
"""
FAILING = PASSING.replace("module == GoHome", "module == Idle").replace("goes home", "idles")
SLOW = """
scenario: a long simulation
tree: {repo}/trees/field_mission.yaml
duration: 61 s
expect:
  - never: collision
"""


def pytest_run(folder: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rA", *args, str(folder)],
                          cwd=folder, capture_output=True, text=True, timeout=240)


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    for name, text in (("a.scenario.yaml", PASSING), ("b.scenario.yaml", FAILING), ("c.scenario.yaml", SLOW)):
        (tmp_path / name).write_text(text.lstrip().replace("{repo}", str(REPO)))
    (tmp_path / "bad.scenario.yaml").write_text("scenario: bad\nexpect:\n  - sometimes: x\n")
    return tmp_path


@pytest.mark.slow
def test_pytest_runs_scenario_files_as_tests(folder: Path) -> None:
    done = pytest_run(folder, "-m", "not slow", "--continue-on-collection-errors")
    out = done.stdout
    assert done.returncode == 1, out
    assert "PASSED a.scenario.yaml::the original goes home on goHomeRequest" in out
    assert "FAILED b.scenario.yaml::the original idles on goHomeRequest" in out
    assert "c.scenario.yaml" not in out and "1 deselected" in out  # slow: left out
    raised = next(i for i, ln in enumerate((REPO / "tests/data/conformance/noise.capture.jsonl").read_text().splitlines())
                  if "goHomeRequest" in ln)
    assert f"b.scenario.yaml:5:5: tick {raised} " in out and "/module = GoHome" in out
    assert "look: rowpilot replay " in out
    assert "bad.scenario.yaml:3:5: an expectation needs one of" in out  # a collection error, the file's line


def test_the_plugin_is_registered_by_the_package() -> None:
    from importlib.metadata import entry_points

    names = {ep.value for ep in entry_points(group="pytest11")}
    assert "rowpilot.app.testing.pytest_plugin" in names
    text = (REPO / "pyproject.toml").read_text()
    assert 'testpaths = ["tests", "scenarios"]' in text


# A conftest that does what py_trees' own test modules do when they are collected (DEBUG for the session), and
# writes down the level each scenario ran at.
DEBUG_CONFTEST = """
import py_trees
import pytest
import rowpilot.app.testing.run as run

py_trees.logging.level = py_trees.logging.Level.DEBUG
_run = run.run_scenario


def _recorded(*args, **kwargs):
    with open("levels.txt", "a") as fh:
        fh.write(py_trees.logging.level.name + "\\n")
    return _run(*args, **kwargs)


run.run_scenario = _recorded


def pytest_sessionfinish(session):
    with open("levels.txt", "a") as fh:
        fh.write("after " + py_trees.logging.level.name + "\\n")
"""


def test_a_scenario_ticks_at_the_default_logging_level_whatever_the_session_set(tmp_path: Path) -> None:
    # At DEBUG the engine ticks every node through stock py_trees (for its debug output): the slow set's whole-field
    # scenarios ran 6 times slower after py_trees' test modules had been collected beside them.
    (tmp_path / "a.scenario.yaml").write_text(PASSING.lstrip().replace("{repo}", str(REPO)))
    (tmp_path / "conftest.py").write_text(DEBUG_CONFTEST)
    done = pytest_run(tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    assert (tmp_path / "levels.txt").read_text().split("\n") == ["INFO", "after DEBUG", ""]  # and put back after
