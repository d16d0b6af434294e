"""Common behaviour of the analysis result objects: plain-data and JSON export, short reprs.

Every result of :mod:`acs.analysis` is a frozen, keyword-only dataclass that inherits
:class:`Result`. ``to_dict()`` turns it into JSON-ready builtins (recursively), ``to_json()``
into text; ``repr()`` is one short line per headline quantity (never a dump of every pole or
frequency point) and ``_repr_html_()`` the same as an HTML table for notebooks. Conventions of
the export:

* numpy scalars and arrays become Python numbers and (nested) lists;
* complex numbers become ``[re, im]`` pairs;
* ``inf``/``-inf`` become the strings ``"inf"``/``"-inf"`` and ``nan`` becomes ``null`` (strict
  JSON has no infinities; a gain margin of ``inf`` is a meaningful value);
* enums become their ``value``;
* fields declared with ``metadata={"export": False}`` (bulky frequency-response arrays kept
  for plotting) are left out unless ``arrays=True`` is passed.

The numerical core never writes files: writing the text is the business of :mod:`acs.io`.
"""

from __future__ import annotations

import dataclasses
import enum
import html
import json
import math
from typing import Any

import numpy as np

#: Schema tag written by :meth:`Result.to_json` so that readers can refuse other versions.
SCHEMA = "acs.analysis/1"


def to_builtin(value: Any, *, arrays: bool = False) -> Any:
    """Convert ``value`` to JSON-ready builtins (see the module docstring)."""
    if isinstance(value, Result):
        return value.to_dict(arrays=arrays)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {
            f.name: to_builtin(getattr(value, f.name), arrays=arrays)
            for f in dataclasses.fields(value)
            if arrays or f.metadata.get("export", True)
        }
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return _float(float(value))
    if isinstance(value, complex | np.complexfloating):
        return [_float(float(value.real)), _float(float(value.imag))]
    if isinstance(value, np.ndarray):
        return (
            [to_builtin(v, arrays=arrays) for v in value.tolist()]
            if value.ndim
            else (to_builtin(value.item(), arrays=arrays))
        )
    if isinstance(value, dict):
        return {str(k): to_builtin(v, arrays=arrays) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_builtin(v, arrays=arrays) for v in value]
    if value is None or isinstance(value, str):
        return value
    raise TypeError(f"cannot export {type(value).__name__} to JSON: {value!r}")


def short_text(value: Any) -> str:
    """``value`` in a few characters: numbers to 4 significant digits, arrays and long
    sequences by their size, nested results by their class."""
    if isinstance(value, enum.Enum):
        return str(value.value)
    if isinstance(value, bool | np.bool_):
        return str(bool(value))
    if isinstance(value, float | np.floating):
        return f"{float(value):.4g}"
    if isinstance(value, complex | np.complexfloating):
        return f"{complex(value):.4g}"
    if isinstance(value, np.ndarray):
        return f"array of shape {value.shape}"
    if isinstance(value, list | tuple):
        if not value:
            return "()"
        if len(value) <= 4 and all(isinstance(v, int | float | str | np.number) for v in value):
            return "(" + ", ".join(short_text(v) for v in value) + ")"
        kinds = sorted({type(v).__name__ for v in value})
        return f"{len(value)} x {'/'.join(kinds)}"
    if isinstance(value, Result):
        return value.headline()
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return f"{type(value).__name__}(...)"
    text = str(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _float(x: float) -> float | str | None:
    if math.isnan(x):
        return None
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x


class Result:
    """Mixin of the analysis result dataclasses: ``to_dict``, ``to_json`` and short reprs.

    A subclass says what its repr shows by overriding :meth:`headline` (one line) and
    :meth:`rows` (``(label, text)`` pairs); the defaults show the scalar fields."""

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        # Put the short repr in the class itself, so that @dataclass (applied after this
        # hook) keeps it instead of generating a field-by-field dump; a class that writes
        # its own __repr__ keeps that.
        if "__repr__" not in cls.__dict__:
            cls.__repr__ = Result.__repr__  # type: ignore[method-assign]

    def headline(self) -> str:
        """One line naming the result (class and name, if any)."""
        name = getattr(self, "name", None)
        return type(self).__name__ + (f" {name!r}" if isinstance(name, str) and name else "")

    def rows(self) -> list[tuple[str, str]]:
        """``(label, text)`` pairs of the headline quantities; default: scalar fields."""
        assert dataclasses.is_dataclass(self)
        out = []
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name != "name" and f.metadata.get("export", True):
                out.append((f.name, short_text(v)))
        return out

    def __repr__(self) -> str:
        rows = self.rows()
        if len(rows) > 14:
            rows = [*rows[:13], ("...", f"{len(rows) - 13} more (to_dict() has everything)")]
        width = max((len(k) for k, _ in rows), default=0)
        return "\n".join([self.headline(), *(f"  {k:<{width}}  {v}" for k, v in rows)])

    def _repr_html_(self) -> str:
        body = "".join(
            f"<tr><th style='text-align:left'>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>"
            for k, v in self.rows()
        )
        return f"<table><caption>{html.escape(self.headline())}</caption>{body}</table>"

    def to_dict(self, *, arrays: bool = False) -> dict[str, Any]:
        """The result as JSON-ready builtins; bulky arrays only with ``arrays=True``."""
        assert dataclasses.is_dataclass(self)
        return {
            f.name: to_builtin(getattr(self, f.name), arrays=arrays)
            for f in dataclasses.fields(self)
            if arrays or f.metadata.get("export", True)
        }

    def to_json(self, *, arrays: bool = False, indent: int | None = 2) -> str:
        """Strict JSON text (no ``Infinity``/``NaN`` tokens) tagged with :data:`SCHEMA`."""
        payload = {"schema": SCHEMA, "kind": type(self).__name__, **self.to_dict(arrays=arrays)}
        return json.dumps(payload, indent=indent, allow_nan=False)


def array_field() -> Any:
    """A dataclass field holding a bulky array: kept for plots, left out of the export."""
    return dataclasses.field(metadata={"export": False})
