"""The JSON Schema (draft 2020-12) of sweep spec files, for editors: ``rowpilot schema --sweep``.

It describes the shape; :func:`rowpilot.app.sweep.spec.load_spec` checks more
(files exist, flags parse, each override names a leaf and parameter of every
tree and its values fit the parameter's type).
"""

from __future__ import annotations

from typing import Any

from rowpilot.core.values import FLAG_NAMES
from rowpilot.sim.worlds import WORLDS

_FLAG = {"type": "string", "pattern": rf"^({'|'.join(FLAG_NAMES)})@\d+(\.\d*)?(-\d+(\.\d*)?)?$",
         "description": "NAME@FROM[-TO] in seconds, as rowpilot sim --flag"}
_SCHEDULE = {"type": "array", "items": _FLAG, "description": "a flag schedule (replaces the field's own)"}
_PATHS = {"oneOf": [{"type": "string"}, {"type": "array", "items": {"type": "string", "minLength": 1}, "minItems": 1}],
          "description": "files or globs, relative to the spec"}
_SEED = {"type": "integer", "minimum": 0}
_GENERATED = {"type": "object", "required": ["generate"], "additionalProperties": False,
              "properties": {"generate": {"type": "string", "minLength": 1,
                                          "description": "a generator spec (rowpilot field generate), relative to the spec"},
                             "count": {"type": "integer", "minimum": 1, "description": "fields to draw"},
                             "first": {**_SEED, "description": "the first field's seed (default 0)"},
                             "seeds": {"type": "array", "items": _SEED, "minItems": 1, "uniqueItems": True,
                                       "description": "the fields' seeds (instead of count and first)"}},
              "oneOf": [{"required": ["count"]}, {"required": ["seeds"]}],
              "description": "fields drawn from a generator spec: seeds first .. first + count - 1, or those listed"}
_FIELDS = {"oneOf": [{"type": "string"}, {"type": "array", "minItems": 1,
                                          "items": {"oneOf": [{"type": "string", "minLength": 1}, _GENERATED]}}],
           "description": "field files or globs, relative to the spec, or generated fields"}
_OVERRIDE_KEY = r"^.+\.[A-Za-z_][A-Za-z0-9_]*$"


def _overrides(single: bool) -> dict[str, Any]:
    value: dict[str, Any] = {} if single else {
        "description": "a list of values (one run each), or one value"}
    return {
        "type": "object",
        "properties": {"initial": {"type": "object", "minProperties": 1,
                                   "additionalProperties": value,
                                   "description": "blackboard values the tree starts with, by key"}},
        "patternProperties": {_OVERRIDE_KEY: value},
        "additionalProperties": False,
        "minProperties": 1,
    }


def sweep_schema() -> dict[str, Any]:
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://rowpilot.invalid/sweep.schema.json",
        "title": "rowpilot sweep spec",
        "type": "object",
        "additionalProperties": False,
        "required": ["fields", "trees", "seeds", "duration"],
        "properties": {
            "name": {"type": "string", "minLength": 1, "description": "the sweep's name (default: the file's stem)"},
            "fields": _FIELDS,
            "trees": _PATHS,
            "seeds": {"oneOf": [
                _SEED,
                {"type": "array", "items": _SEED, "minItems": 1, "uniqueItems": True},
                {"type": "object", "required": ["from", "to"], "additionalProperties": False,
                 "properties": {"from": _SEED, "to": _SEED}, "description": "from..to, both included"},
                {"const": "field", "description": "each generated field's own seed (0 for a field file)"},
            ], "description": "rowpilot sim --seed values"},
            "until_done": {"type": "boolean", "description": "rowpilot sim --until-done: a run ends once the field is done"},
            "operator": {"type": "number", "minimum": 0,
                         "description": "rowpilot sim --operator: seconds before a simulated operator answers a call for help"},
            "duration": {"oneOf": [{"type": "number", "exclusiveMinimum": 0}, {"const": "field"}],
                         "description": "simulated seconds per run; 'field': each field file's own duration"},
            "rate": {"type": "number", "exclusiveMinimum": 0, "default": 100, "description": "control ticks per second"},
            "batch": {"type": "integer", "minimum": 1, "description": "runs per Dask task (default: by run length)"},
            "world": {"oneOf": [{"enum": list(WORLDS)},
                                {"type": "array", "items": {"enum": list(WORLDS)}, "minItems": 1, "uniqueItems": True}],
                      "default": "2d", "description": "the simulator (rowpilot sim --world); a list runs each"},
            "flags": {"oneOf": [
                {"type": "null"},
                {"const": "field", "description": "each field's own schedule (as without 'flags')"},
                _FLAG,
                _SCHEDULE,
                {"type": "array", "minItems": 1,
                 "items": {"oneOf": [_SCHEDULE, {"const": "field", "description": "the field's own schedule"}]},
                 "description": "several schedules, one run each"},
            ]},
            "overrides": {"oneOf": [
                _overrides(single=False),
                {"type": "object", "additionalProperties": False, "required": ["rows"],
                 "properties": {"rows": {"type": "array", "minItems": 1, "items": _overrides(single=True)}},
                 "description": "explicit combinations, one run each"},
            ], "description": "tree parameters (NODE.param or PATH/NODE.param) and initial values to vary"},
        },
    }
