"""A pytest plugin: every ``*.scenario.yaml`` pytest finds is a test, run as ``rowpilot test`` runs it.

Installed with rowpilot (``[project.entry-points.pytest11]``), so ``python
-m pytest scenarios/`` (or a ``testpaths`` holding ``scenarios``) runs them.
A scenario longer than a minute of simulation (or marked ``slow: true``)
gets pytest's ``slow`` mark: ``-m 'not slow'`` leaves it out. A bad file
fails its collection with the file's ``file:line:col: message``; a
failing scenario shows each broken expectation's line (its tick and the
values seen) and the ``rowpilot replay`` line to look at it.

Nothing heavy is imported until a scenario file is collected.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

SUFFIX = ".scenario.yaml"


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "slow: a scenario simulating more than a minute (or marked slow: true)")


def pytest_collect_file(parent: pytest.Collector, file_path: Path) -> "ScenarioFile | None":
    if file_path.name.endswith(SUFFIX):
        return ScenarioFile.from_parent(parent, path=file_path)
    return None


class ScenarioFailed(Exception):
    pass


class ScenarioFile(pytest.File):
    def collect(self) -> list["ScenarioItem"]:
        from rowpilot.app.testing.scenario import load_scenario
        from rowpilot.core.yamlfile import FileError

        try:
            sc, _ = load_scenario(self.path)
        except FileError as exc:
            raise self.CollectError(str(exc)) from None
        item = ScenarioItem.from_parent(self, name=sc.name)
        if sc.slow:
            item.add_marker(pytest.mark.slow)
        return [item]


class ScenarioItem(pytest.Item):
    def runtest(self) -> None:
        import py_trees

        # At py_trees' logging level of `rowpilot test` (INFO): a module that set DEBUG for the session (py_trees'
        # own test modules do, when they are collected) would have the engine tick every node through stock
        # py_trees, for its debug output: the same run, 6-8 times slower.
        level = py_trees.logging.level
        py_trees.logging.level = py_trees.logging.Level.INFO
        try:
            self._run(py_trees)
        finally:
            py_trees.logging.level = level

    def _run(self, py_trees: Any) -> None:
        from rowpilot.app.testing.run import run_scenario

        try:
            out = run_scenario(self.path)
        finally:
            py_trees.blackboard.Blackboard.clear()
        if out.passed:
            return
        from rowpilot.app.testing.report import broken_lines, capture_folder, capture_path, replay_line

        lines = broken_lines(out)
        if out.first is not None:
            capture: Path | str | None = out.capture
            if out.simulated:  # the same run again, recorded, for the replay line
                folder = capture_folder()
                folder.mkdir(parents=True, exist_ok=True)
                capture = capture_path(folder, self.path)
                try:
                    run_scenario(self.path, record=capture)
                finally:
                    py_trees.blackboard.Blackboard.clear()
            lines.append(replay_line(out, capture))
        raise ScenarioFailed("\n".join(lines))

    def repr_failure(self, excinfo: Any, style: Any = None) -> str:
        if isinstance(excinfo.value, ScenarioFailed):
            return str(excinfo.value)
        return str(super().repr_failure(excinfo))

    def reportinfo(self) -> tuple[Path, int, str]:
        return self.path, 0, f"scenario: {self.name}"
