"""``rowpilot export --format btcpp``: BehaviorTree.CPP's own parser loads every shipped tree.

behaviortreepy (BehaviorTree.CPP 4 bindings) registers leaves from Python
without ports, so the test registers every node model the export declares,
loads the XML with each leaf's attributes left out (BehaviorTree.CPP rejects
attributes a registered node does not declare), and checks the attributes
separately against the export's own ``<TreeNodesModel>``. Then BehaviorTree.CPP's
Groot2 publisher serves the tree it built, and its node structure, names, uids
and subtree paths must be the export's, node for node.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import behaviortreepy as btpy
import pytest

from rowpilot.trees import load_tree
from rowpilot.trees.btcpp import export

from tests.support.groot2_client import Groot2Client
from tests.support.ports import free_port

TREES = sorted((Path(__file__).resolve().parents[3] / "trees").glob("*.yaml"))
MODEL_KINDS = ("Action", "Condition", "Decorator", "Control")


def main_trees() -> list[Path]:
    """Tree files that are missions (not only included by another)."""
    return [p for p in TREES if load_tree(p).files[0] == p.resolve()]


def structure(xml: str) -> list[tuple]:
    """(depth, tag, name, uid, fullpath) of every node, BehaviorTree by BehaviorTree in document order."""
    root = ET.fromstring(xml)
    out = []

    def walk(elem: ET.Element, depth: int) -> None:
        for child in elem:
            out.append((depth, child.tag, child.get("name") if child.tag != "SubTree" else None,
                        child.get("_uid"), child.get("_fullpath")))
            walk(child, depth + 1)

    for bt in root.findall("BehaviorTree"):
        out.append((0, "BehaviorTree", bt.get("ID"), None, bt.get("_fullpath")))
        walk(bt, 1)
    return out


def load_in_btcpp(xml: str) -> btpy.Tree:
    doc = ET.fromstring(xml)
    models = {m.get("ID"): m for m in doc.find("TreeNodesModel") if m.tag in MODEL_KINDS}
    factory = btpy.BehaviorTreeFactory()
    for model_id, model in models.items():
        if model.tag == "Condition":
            factory.register_simple_condition(model_id, lambda node: btpy.NodeStatus.SUCCESS)
        elif model.tag == "Action":
            factory.register_simple_action(model_id, lambda node: btpy.NodeStatus.SUCCESS)
        elif model.tag == "Decorator":
            factory.register_simple_decorator(model_id, lambda status, node: status)
    for elem in doc.iter():
        if elem.tag in models:
            for attr in [a for a in elem.attrib if a not in ("name", "ID") and not a.startswith("_")]:
                del elem.attrib[attr]
    return factory.create_tree_from_text(ET.tostring(doc, encoding="unicode"))


@pytest.mark.parametrize("path", main_trees(), ids=lambda p: p.name)
def test_behaviortree_cpp_loads_the_export_and_builds_the_same_nodes(path: Path) -> None:
    loaded = load_tree(path)
    tree = load_in_btcpp(export(loaded).xml)
    port = free_port()
    publisher = btpy.Groot2Publisher(tree, port)
    client = Groot2Client(port)
    try:
        served = client.full_tree()
    finally:
        client.close()
        del publisher
    assert structure(served) == structure(export(loaded, metadata=True).xml)


@pytest.mark.parametrize("path", TREES, ids=lambda p: p.name)
def test_every_leaf_attribute_is_a_port_its_model_declares(path: Path) -> None:
    doc = ET.fromstring(export(load_tree(path)).xml)
    models = {m.get("ID"): {p.get("name") for p in m} for m in doc.find("TreeNodesModel")}
    checked = 0
    for bt in doc.findall("BehaviorTree"):
        for elem in bt.iter():
            if elem.tag in models:
                extra = {a for a in elem.attrib if a != "name" and not a.startswith("_")} - models[elem.tag]
                assert not extra, f"{elem.tag} {elem.get('name')!r}: attributes {extra} not in its model"
                checked += 1
    assert checked > 0


def test_subtrees_are_behaviour_trees_with_their_remaps() -> None:
    doc = ET.fromstring(export(load_tree(Path(__file__).resolve().parents[3] / "trees" / "demo.yaml")).xml)
    subtrees = [st for bt in doc.findall("BehaviorTree") for st in bt.iter("SubTree")]  # (the model's are not nodes)
    assert subtrees, "demo.yaml includes demo_module.yaml"
    defined = {bt.get("ID") for bt in doc.findall("BehaviorTree")}
    for st in subtrees:
        assert st.get("ID") in defined and st.get("_autoremap") == "true"


def test_memory_decides_reactive_or_resuming_composites(tmp_path: Path) -> None:
    tree = tmp_path / "t.yaml"
    tree.write_text(
        "tree:\n  sequence: Top\n  memory: true\n  children:\n"
        "    - selector: Pick\n      children:\n        - leaf: Success\n"
        "    - inverter: Not\n      child:\n        leaf: Failure\n"
    )
    doc = ET.fromstring(export(load_tree(tree)).xml)
    body = doc.find("BehaviorTree")[0]
    assert body.tag == "Sequence" and body[0].tag == "ReactiveFallback" and body[1].tag == "Inverter"
