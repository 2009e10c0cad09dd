"""The generated JSON Schema: valid, accepts every shipped tree, rejects what the loader rejects."""

from __future__ import annotations

import jsonschema
import pytest
import yaml

from rowpilot.trees import TREES_DIR
from rowpilot.trees.schema import tree_schema


@pytest.fixture(scope="module")
def schema() -> dict:
    s = tree_schema()
    jsonschema.Draft202012Validator.check_schema(s)
    return s


@pytest.mark.parametrize("path", sorted(TREES_DIR.glob("*.yaml")), ids=lambda p: p.name)
def test_accepts_the_shipped_trees(schema: dict, path) -> None:
    jsonschema.validate(yaml.safe_load(path.read_text()), schema)


@pytest.mark.parametrize(
    "tree",
    [
        {"leaf": "InRow", "threshold": "far"},  # mistyped parameter
        {"sequence": "S", "children": [{"leaf": "InRow", "bogus": 1}]},  # unknown parameter
        {"leaf": "SetDirection", "to": "sideways"},  # not one of the choices
        {"inverter": "N"},  # decorator without a child
        {"leaf": "Set", "key": "module"},  # missing required parameter
    ],
)
def test_rejects_what_the_loader_rejects(schema: dict, tree: dict) -> None:
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"tree": tree}, schema)


def test_describes_parameters_and_defaults(schema: dict) -> None:
    goal = schema["$defs"]["leaf_GoalHandler"]["properties"]
    assert goal["side_goal"]["default"] == 450 and goal["side_goal"]["type"] == "integer"
    assert "fuzzy goal" in goal["side_goal"]["description"]
