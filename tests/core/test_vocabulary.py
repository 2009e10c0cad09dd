"""core/vocabulary.py: one set of type rules and words for tree files, their schema and field files."""

from __future__ import annotations

import math
from typing import Literal

import jsonschema
import pytest

from rowpilot.behaviours.base import FlagName
from rowpilot.core.vocabulary import json_type, type_problem


@pytest.mark.parametrize("annotation, good, bad, words", [
    (int, 3, 3.5, "must be a whole number, not 3.5"),
    (int, -1, True, "must be a whole number, not True"),
    (float, 2, math.nan, "must be a number, not nan"),
    (float, 0.5, "fast", "must be a number, not 'fast'"),
    (bool, False, 0, "must be true or false, not 0"),
    (Literal["left", "right"], "left", "rigth", "must be one of 'left', 'right', not 'rigth' (did you mean 'right'?)"),
    (list[FlagName], ["armBusy"], ["armBusi"], "item 'armBusi': must be a flag name"),
    (tuple[float, float], [1, 2.5], [1], "must be a list of 2 numbers, not [1]"),
    (int | None, None, "x", "must be a whole number (or null), not 'x'"),
])
def test_problems_and_json_schema_agree(annotation, good, bad, words) -> None:
    assert type_problem(good, annotation) is None
    problem = type_problem(bad, annotation)
    assert problem is not None and problem.startswith(words), problem
    schema = json_type(annotation)
    jsonschema.validate(good, schema)
    if not (isinstance(bad, float) and math.isnan(bad)):  # JSON has no NaN to reject
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(bad, schema)


def test_tree_and_field_files_word_a_mistake_the_same(tmp_path) -> None:
    from rowpilot.sim.field import load_field
    from rowpilot.trees import load_tree
    from rowpilot.core.yamlfile import FileError

    tree = tmp_path / "t.yaml"
    tree.write_text("tree: {leaf: InRow, threshold: 1.5}\n")
    field = tmp_path / "f.yaml"
    field.write_text("beds: {count: 1.5, width: 0.8, length: 10}\n")
    messages = []
    for load, path in ((load_tree, tree), (load_field, field)):
        with pytest.raises(FileError) as info:
            load(path)
        messages.append(info.value.message)
    assert messages == ["'threshold' must be a whole number, not 1.5", "'count' must be a whole number, not 1.5"]
