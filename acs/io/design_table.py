"""The :class:`DesignTable` of the design-file readers: a TOML table whose errors are
:class:`acs.design.errors.DesignError`, with the helpers design files need (optional
sub-tables, per-axis triples, flags)."""

from __future__ import annotations

import numpy as np

from acs.design.errors import DesignError
from acs.io.toml_schema import MISSING, Table, is_number, show, type_name

__all__ = ["DesignTable"]


class DesignTable(Table):
    """A :class:`Table` whose errors are :class:`DesignError`."""

    def error(self, message: str) -> DesignError:  # type: ignore[override]
        return DesignError(message, where=self.where)

    def table(self, key: str) -> DesignTable:
        value = self._get(key, MISSING)
        if not isinstance(value, dict):
            raise self.error(
                f"{self.name(key)} must be a table, got {type_name(value)} {show(value)}"
            )
        return DesignTable(value, self.where, self.name(key) + ".")

    def sub(self, key: str, allowed: tuple[str, ...]) -> DesignTable:
        """Optional sub-table (empty if absent), unknown keys checked."""
        t = self.table(key) if self.has(key) else DesignTable({}, self.where, self.name(key) + ".")
        t.check_keys(allowed)
        return t

    def triple(
        self, key: str, *, scale: float = 1.0, default: object = MISSING, positive: bool = True
    ) -> tuple[float, float, float]:
        """A number (all three axes) or an array of 3 numbers, times ``scale``."""
        if not self.has(key):
            if default is MISSING:
                raise self.error(f"missing required key {self.name(key)!r}")
            return default  # type: ignore[return-value]
        v = self.data[key]
        arr = np.full(3, self.number(key)) if is_number(v) else self.array(key, (3,))
        if positive and np.any(arr <= 0):
            raise self.error(f"{self.name(key)} must be > 0, got {show(v)}")
        a = arr * scale
        return (float(a[0]), float(a[1]), float(a[2]))

    def flag(self, key: str, default: bool) -> bool:
        if not self.has(key):
            return default
        v = self.data[key]
        if not isinstance(v, bool):
            raise self.error(
                f"{self.name(key)} must be true or false, got {type_name(v)} {show(v)}"
            )
        return v
