"""``rowpilot import``: BehaviorTree.CPP v4 XML back into tree files that tick as the originals do."""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from rowpilot.app.cli import main
from rowpilot.app.commands.replay import replay
from rowpilot.app.sessions.sim import Simulation
from rowpilot.sim.field import load_field
from rowpilot.trees import DEMO, FIELD_MISSION, MISSION, load_tree
from rowpilot.trees.btcpp import export

REPO = Path(__file__).resolve().parents[2]
CONFORMANCE = REPO / "tests" / "data" / "conformance"
TREES = sorted((REPO / "trees").glob("*.yaml"))
GROOT2 = Path(__file__).resolve().parent / "data" / "groot2_mission.xml"


def imported(tmp_path: Path, xml: Path, name: str = "imported.yaml") -> Path:
    out = tmp_path / name
    assert main(["import", str(xml), "-o", str(out)]) == 0
    return out


def exported(tmp_path: Path, tree: Path) -> Path:
    xml = tmp_path / (tree.stem + ".xml")
    assert main(["export", str(tree), "-o", str(xml)]) == 0
    return xml


def nodes(xml: str) -> list[tuple]:
    """Every node of an export: tag, name and attributes, BehaviorTree by BehaviorTree (the main one's ID aside)."""
    main_id = ET.fromstring(xml).get("main_tree_to_execute")
    root = ET.fromstring(xml.replace(f'"{main_id}"', '"MAIN"'))  # the main tree is named after its file
    out: list[tuple] = []
    for bt in root.findall("BehaviorTree"):
        out.extend((e.tag, tuple(sorted(e.attrib.items()))) for e in bt.iter())
    out.extend((m.tag, ET.tostring(m, encoding="unicode")) for m in root.find("TreeNodesModel"))
    return out


def trace(capture: Path, tree: Path) -> str:
    out = io.StringIO()
    replay(capture, tree, out=out)
    return out.getvalue()


@pytest.mark.parametrize("tree", TREES, ids=lambda p: p.name)
def test_every_exported_shipped_tree_imports_and_exports_the_same(tmp_path: Path, tree: Path) -> None:
    back = imported(tmp_path, exported(tmp_path, tree))
    assert nodes(export(load_tree(back)).xml) == nodes(export(load_tree(tree)).xml)
    assert load_tree(back).initial == load_tree(tree).initial


@pytest.mark.parametrize("capture, tree", [("mock", MISSION), ("noise", MISSION), ("demo", DEMO)])
def test_the_round_trip_ticks_identically_on_the_conformance_captures(tmp_path: Path, capture: str, tree: Path) -> None:
    back = imported(tmp_path, exported(tmp_path, tree))
    path = CONFORMANCE / f"{capture}.capture.jsonl"
    assert trace(path, back) == trace(path, tree)


def _sim_trace(tree) -> str:
    field = load_field()
    out = io.StringIO()
    sim = Simulation(field, tree, seed=1, trace=out)
    sim.flags.toggle("basketFull")  # raised from the start: GoHome as well as Picking
    try:
        sim.run(6.0)
        sim.flags.toggle("basketFull")
        sim.run(14.0)
    finally:
        sim.close()
    return out.getvalue()


def test_the_round_trip_ticks_identically_in_a_simulated_run(tmp_path: Path) -> None:
    back = imported(tmp_path, exported(tmp_path, FIELD_MISSION))
    a, b = _sim_trace(back), _sim_trace(FIELD_MISSION)
    assert a == b and a.count("\n") == 2000 and '"GoHome"' in a and '"Picking"' in a


def test_a_hand_written_groot2_file_ticks_as_the_original_mission(tmp_path: Path) -> None:
    back = imported(tmp_path, GROOT2)
    text = back.read_text()
    assert "subtrees:" in text and "switch: GoHome state" in text and "remap:" in text
    for capture in ("mock", "noise"):
        path = CONFORMANCE / f"{capture}.capture.jsonl"
        assert trace(path, back) == trace(path, MISSION)


def _bad(tmp_path: Path, body: str, extra: str = "") -> Path:
    path = tmp_path / "bad.xml"
    path.write_text(f'<root BTCPP_format="4" main_tree_to_execute="M">\n  <BehaviorTree ID="M">\n{body}\n  </BehaviorTree>\n{extra}</root>\n')
    return path


@pytest.mark.parametrize("body, extra, line, message", [
    ("    <FollowRoe/>", "", 3, "no rowpilot node type 'FollowRoe' (did you mean 'FollowRoute'?)"),
    ('    <Sequence>\n      <InRow _skipIf="x > 1"/>\n    </Sequence>', "", 4, "_skipIf: BehaviorTree.CPP's scripted"),
    ('    <Script code="x := 1"/>', "", 3, "scripting language"),
    ('    <SubTree ID="S" target="3"/>', '  <BehaviorTree ID="S">\n    <InRow/>\n  </BehaviorTree>\n', 3, "is a constant"),
    ('    <SubTree ID="S"/>', '  <BehaviorTree ID="S">\n    <Set key="{module}" value="Idle"/>\n  </BehaviorTree>\n', 6,
     "is private to this subtree"),
    ('    <Parallel success_count="2" failure_count="2">\n      <InRow/>\n      <InRow/>\n      <InRow/>\n    </Parallel>',
     "", 3, "has no py_trees policy"),
    ('    <Set key="{no__such}" value="1"/>', "", 3, "unknown blackboard key '/no/such'"),
    ('    <SetDirection to="sideways"/>', "", 3, "to of SetDirection must be one of"),
    ('    <InRow speed="2"/>', "", 3, "InRow has no port or parameter 'speed'"),
    ('    <Check key="{go_home__phase}" value="HOME"/>', "", 3, "'HOME' is not a value of /go_home/phase"),
    ('    <Sequence>\n      <Set key="{module}" value="GoHome"/>\n      <Compare key="{module}" other="{nope}"/>\n'
     '    </Sequence>', "", 5, "unknown blackboard key '/nope'"),
    ("    <InRow>", "", 4, "XML: mismatched tag"),
])
def test_what_has_no_rowpilot_equivalent_is_one_error_at_its_place(tmp_path, capsys, body, extra, line, message) -> None:
    path = _bad(tmp_path, body, extra)
    assert main(["import", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err and err.count("\n") == 0, err
    assert err.startswith(f"{path}:{line}:") and message in err, err


def test_a_doctype_is_refused(tmp_path: Path, capsys) -> None:
    path = tmp_path / "x.xml"
    path.write_text('<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY a "aaaa">]>\n<root BTCPP_format="4"/>\n')
    assert main(["import", str(path)]) == 2
    assert f"{path}:2:" in capsys.readouterr().err


def test_what_behaviortree_cpp_has_no_attribute_for_comes_back(tmp_path: Path) -> None:
    tree = tmp_path / "t.yaml"
    tree.write_text(
        "keys: {/my/mode: {doc: the mode, values: [A, B]}}\n"
        "initial: {my/mode: A, field/aisles: 3}\n"
        "tree:\n  parallel: Root\n  policy: success_on_all\n  synchronise: false\n  children:\n"
        "    - leaf: Check\n      key: my/mode\n      value: A\n"
        "    - one_shot: Once\n      policy: on_completion\n      child:\n        leaf: Success\n")
    back = imported(tmp_path, exported(tmp_path, tree))
    loaded = load_tree(back)
    assert loaded.root.policy.synchronise is False and loaded.initial == {"/my/mode": "A", "/field/aisles": 3}
    assert "/my/mode" in loaded.keys
    assert type(loaded.root.children[1]).__name__ == "OneShot"
    assert nodes(export(loaded).xml) == nodes(export(load_tree(tree)).xml)
