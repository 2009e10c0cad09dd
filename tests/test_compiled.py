"""The compiled build (rowpilot/compiled.py, setup.py): in use after install, and bit for bit the sources' runs.

Every simulated run is made twice in fresh processes, compiled and with
``ROWPILOT_PURE_PYTHON=1`` (the sources), and everything it recorded is
compared: capture, trace, metrics, every node's status and message at every
tick. The long runs' source run also has every fast path's plain reference
patched in (tests/support/all_plain.py), so one pair of runs a field holds
both. The hypothesis tests and short runs of the fast paths against their plain
references (tests/*/test_fast_*.py) run on whichever build is installed:
compiled, in CI.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from rowpilot import compiled
from rowpilot.trees import FIELD_MISSION, MISSION

RUN = Path(__file__).parent / "support" / "compiled_run.py"
REPO = Path(__file__).resolve().parents[1]
DATA_FIELDS = REPO / "tests" / "data" / "fields"


def run(tree: Path, field: str, seconds: float, pure: bool, plain: bool = False) -> dict:
    env = {k: v for k, v in os.environ.items() if k != compiled.ENV}
    if pure:
        env[compiled.ENV] = "1"
    done = subprocess.run([sys.executable, str(RUN), str(tree), field, str(seconds), *(["--plain"] if plain else [])],
                          capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


def both(tree: Path, field: str, seconds: float, plain_paths: bool = False, shows: tuple[str, ...] = ()) -> None:
    fast, plain = run(tree, field, seconds, pure=False), run(tree, field, seconds, pure=True, plain=plain_paths)
    assert fast["compiled"], f"the run was not compiled: {fast['reason']}"
    assert not plain["compiled"]
    assert fast["ticks"] == plain["ticks"] == round(seconds * 100)
    assert fast["digest"] == plain["digest"]
    for shown in shows:
        assert any(shown in m for m in fast["messages"]), f"the run never shows {shown!r}: it does not test what it is for"


def test_the_install_runs_the_compiled_build() -> None:
    """After ``pip install -e .`` on a machine with a C compiler (CI's), every listed module is an extension."""
    if compiled.pure_requested():
        pytest.fail(f"{compiled.ENV} is set: this test checks the compiled build (unset it)")
    status = compiled.status()
    assert status.compiled, f"not the compiled build: {status.reason}"
    for module in compiled.MODULES:
        __import__(module)
        assert not sys.modules[module].__file__.endswith(".py"), module


def test_the_sources_are_imported_when_asked() -> None:
    code = "import rowpilot.compiled as c, rowpilot.sim.world as w; print(c.status().compiled, w.__file__)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, compiled.ENV: "1"}).stdout.split()
    assert out[0] == "False" and out[1].endswith("world.py")


def test_an_edited_source_is_imported_not_its_old_build(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A build record whose digest is not the source's: the sources are imported (all of them), with the reason."""
    recorded = json.loads(compiled.MANIFEST.read_text())
    recorded["modules"]["rowpilot.sim.robot"] = "0" * 64
    manifest = tmp_path / "compiled.json"
    manifest.write_text(json.dumps(recorded))
    monkeypatch.setattr(compiled, "MANIFEST", manifest)
    monkeypatch.delenv(compiled.ENV, raising=False)
    status, sources = compiled._judge()
    assert not status.compiled and "rowpilot.sim.robot changed since the build" in status.reason
    assert set(sources) == set(compiled.MODULES)
    spec = compiled._SourceFinder(sources).find_spec("rowpilot.sim.world")
    assert spec is not None and spec.origin.endswith("world.py")
    assert compiled._SourceFinder(sources).find_spec("rowpilot.sim.field") is None  # not compiled: left alone
    manifest.unlink()
    status, _ = compiled._judge()
    assert not status.compiled and "compiled.json is missing" in status.reason


def test_the_build_record_names_every_compiled_module_and_its_source() -> None:
    recorded = json.loads(compiled.MANIFEST.read_text())["modules"]
    assert set(recorded) == set(compiled.MODULES)
    for module, path in compiled.MODULES.items():
        assert recorded[module] == compiled.source_digest(REPO / path), f"{path} changed since the build"


def test_the_field_mission_runs_bit_for_bit_as_from_source() -> None:
    both(FIELD_MISSION, "default.yaml", 25.0)  # the slow set runs it home and back (short_mission)


def test_the_original_mission_runs_bit_for_bit_as_from_source() -> None:
    both(MISSION, "plants.yaml", 30.0)


@pytest.mark.slow
@pytest.mark.parametrize("field, seconds, shows", [
    # the default field with every path early (tests/data/fields/short_mission.yaml): the first turn round a
    # crate (71 s), GoHome (96 s), stopped by a person in the lane home (162 s), back (185 s). The turn's lane
    # now steps out round the crate before a curve would touch it, so no curve is straightened here:
    # tests/behaviours/test_fast_leaves.py holds that branch to its plain formulation.
    pytest.param(str(DATA_FIELDS / "short_mission.yaml"), 190.0,
                 ("stopped: obstacle", "[v: BACK][e: BACK]"), id="short_mission-190.0"),
    pytest.param("variants/nav_post_aisle.yaml", 35.0, ("stopped: obstacle",), id="nav_post_aisle-35.0"),  # a post: 27 s
    # (nav_single_plants and nav_tank_worst ran the same code paths again; tests/sim and the fast-path tests run them)
])
@pytest.mark.timeout(900)  # two 600 s runs, one from source: past the suite's 300 s on a loaded machine
def test_field_mission_runs_bit_for_bit_as_from_source_with_every_plain_reference(field: str, seconds: float,
                                                                                    shows: tuple[str, ...]) -> None:
    """The shipped build (compiled, every fast path) against the plainest: the sources with every fast path's plain
    reference patched in (tests/support/all_plain.py). One pair of runs a field holds the compiled build and all
    four families of fast paths (tests/test_fast_paths.py, tests/behaviours/test_fast_leaves.py and test_fast_small.py,
    tests/sim/test_fast_world.py: their short runs name the family when this differs)."""
    both(FIELD_MISSION, field, seconds, plain_paths=True, shows=shows)
