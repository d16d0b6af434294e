"""The small JSON Schema checker: each supported keyword accepts and rejects."""

from __future__ import annotations

import pytest

from acs.errors import AcsInputError
from acs.io.json_schema import validate

SCHEMA = {
    "type": "object",
    "required": ["n", "kind"],
    "additionalProperties": False,
    "properties": {
        "n": {"type": "integer", "minimum": 1},
        "x": {"type": "number", "exclusiveMinimum": 0},
        "kind": {"enum": ["a", "b"]},
        "v": {"const": 1},
        "tags": {"type": "array", "items": {"type": "string"}, "minItems": 1, "maxItems": 2},
        "m": {"$ref": "#/$defs/m"},
        "either": {"oneOf": [{"type": "string"}, {"type": "integer", "minimum": 0}]},
    },
    "$defs": {"m": {"type": "object", "additionalProperties": {"type": ["number", "null"]}}},
}


def test_valid_document() -> None:
    doc = {"n": 2, "x": 0.5, "kind": "a", "v": 1, "tags": ["t"], "m": {"a": 1.0, "b": None},
           "either": 3}  # fmt: skip
    assert validate(doc, SCHEMA) == []


@pytest.mark.parametrize(
    ("patch", "where"),
    [
        ({"n": 0}, "$.n: 0 < minimum 1"),
        ({"n": 1.5}, "$.n: expected integer"),
        ({"n": True}, "$.n: expected integer"),
        ({"x": 0.0}, "$.x: 0.0 <= exclusive minimum 0"),
        ({"kind": "c"}, "$.kind: 'c' is not one of"),
        ({"v": 2}, "$.v: expected 1"),
        ({"tags": []}, "$.tags: 0 items < minItems 1"),
        ({"tags": ["a", "b", "c"]}, "$.tags: 3 items > maxItems 2"),
        ({"tags": [1]}, "$.tags[0]: expected string"),
        ({"m": {"a": "s"}}, "$.m.a: expected number or null"),
        ({"either": -1}, "$.either: matches 0 of the oneOf"),
        ({"extra": 1}, "$: unexpected key 'extra'"),
    ],
)
def test_each_keyword_rejects(patch: dict, where: str) -> None:
    doc = {"n": 2, "kind": "a", **patch}
    errors = validate(doc, SCHEMA)
    assert any(e.startswith(where) for e in errors), errors


def test_missing_key_and_unsupported_keyword() -> None:
    assert validate({"n": 1}, SCHEMA) == ["$: missing required key 'kind'"]
    with pytest.raises(AcsInputError, match=r"unsupported keyword\(s\) \['pattern'\]"):
        validate("x", {"type": "string", "pattern": "^x$"})
