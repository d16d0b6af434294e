"""A small JSON Schema (draft 2020-12 subset) validator, so acs needs no ``jsonschema``.

Supported keywords: ``type`` (one or a list), ``properties``, ``required``,
``additionalProperties`` (bool or schema), ``items``, ``enum``, ``const``, ``minimum``,
``exclusiveMinimum``, ``minItems``, ``maxItems``, ``$ref`` to ``#/$defs/<name>``, ``oneOf``.
Anything else in a schema is an error (so a schema cannot silently ask for more than is
checked). Used for the controller export (:mod:`acs.io.export_file`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from acs.errors import AcsInputError

__all__ = ["validate"]

_KNOWN = {
    "$schema", "$id", "$defs", "title", "description", "type", "properties", "required",
    "additionalProperties", "items", "enum", "const", "minimum", "exclusiveMinimum",
    "minItems", "maxItems", "$ref", "oneOf",
}  # fmt: skip

_TYPES: dict[str, tuple[type, ...]] = {
    "object": (dict,),
    "array": (list,),
    "string": (str,),
    "boolean": (bool,),
    "null": (type(None),),
    "number": (int, float),
    "integer": (int,),
}


def _is(value: Any, kind: str) -> bool:
    if kind in ("number", "integer") and isinstance(value, bool):
        return False
    if kind == "integer" and isinstance(value, float):
        return value.is_integer()
    return isinstance(value, _TYPES[kind])


def validate(doc: Any, schema: Mapping[str, Any]) -> list[str]:
    """Errors of ``doc`` against ``schema`` as ``"<json path>: <why>"`` (empty: valid)."""
    errors: list[str] = []
    _check(doc, schema, schema, "$", errors)
    return errors


def _check(
    v: Any, s: Mapping[str, Any], root: Mapping[str, Any], path: str, err: list[str]
) -> None:
    unknown = set(s) - _KNOWN
    if unknown:
        raise AcsInputError(f"JSON schema at {path}: unsupported keyword(s) {sorted(unknown)}")
    if "$ref" in s:
        ref = s["$ref"]
        if not ref.startswith("#/$defs/"):
            raise AcsInputError(f"JSON schema at {path}: only '#/$defs/...' refs, got {ref!r}")
        _check(v, root["$defs"][ref[len("#/$defs/") :]], root, path, err)
    if "oneOf" in s:
        n_ok = sum(not validate_sub(v, sub, root) for sub in s["oneOf"])
        if n_ok != 1:
            err.append(f"{path}: matches {n_ok} of the oneOf alternatives, not exactly 1")
    if "type" in s:
        kinds = s["type"] if isinstance(s["type"], list) else [s["type"]]
        if not any(_is(v, k) for k in kinds):
            err.append(f"{path}: expected {' or '.join(kinds)}, got {type(v).__name__} {v!r:.60}")
            return
    if "enum" in s and v not in s["enum"]:
        err.append(f"{path}: {v!r} is not one of {s['enum']}")
    if "const" in s and v != s["const"]:
        err.append(f"{path}: expected {s['const']!r}, got {v!r}")
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        if "minimum" in s and v < s["minimum"]:
            err.append(f"{path}: {v} < minimum {s['minimum']}")
        if "exclusiveMinimum" in s and v <= s["exclusiveMinimum"]:
            err.append(f"{path}: {v} <= exclusive minimum {s['exclusiveMinimum']}")
    if isinstance(v, dict):
        _object(v, s, root, path, err)
    if isinstance(v, list):
        if "minItems" in s and len(v) < s["minItems"]:
            err.append(f"{path}: {len(v)} items < minItems {s['minItems']}")
        if "maxItems" in s and len(v) > s["maxItems"]:
            err.append(f"{path}: {len(v)} items > maxItems {s['maxItems']}")
        if "items" in s:
            for i, item in enumerate(v):
                _check(item, s["items"], root, f"{path}[{i}]", err)


def validate_sub(v: Any, s: Mapping[str, Any], root: Mapping[str, Any]) -> list[str]:
    errors: list[str] = []
    _check(v, s, root, "$", errors)
    return errors


def _object(
    v: dict[str, Any], s: Mapping[str, Any], root: Mapping[str, Any], path: str, err: list[str]
) -> None:
    props = s.get("properties", {})
    for k in s.get("required", []):
        if k not in v:
            err.append(f"{path}: missing required key {k!r}")
    extra = s.get("additionalProperties", True)
    for k, item in v.items():
        if k in props:
            _check(item, props[k], root, f"{path}.{k}", err)
        elif extra is False:
            err.append(f"{path}: unexpected key {k!r}")
        elif isinstance(extra, Mapping):
            _check(item, extra, root, f"{path}.{k}", err)
