"""C99 literals of exported data: identifiers, doubles that read back exactly, arrays.
Shared by the generated controller code (:mod:`acs.export.ccode`, :mod:`acs.export.mpc_code`)
and the constants header (:mod:`acs.io.export_file`)."""

from __future__ import annotations

import math
import re

import numpy as np

from acs.errors import AcsInputError


def c_identifier(name: str) -> str:
    """A C identifier from a design name (non-alphanumerics -> ``_``, no leading digit)."""
    s = re.sub(r"[^A-Za-z0-9_]", "_", name)
    return s if s and not s[0].isdigit() else f"c_{s}"


def c_double(x: float) -> str:
    """A C99 double literal that reads back to exactly ``x``."""
    x = float(x)
    if math.isnan(x):
        raise AcsInputError("a NaN cannot be written as a C constant")
    if math.isinf(x):
        return "HUGE_VAL" if x > 0 else "(-HUGE_VAL)"
    r = repr(x)
    return r if any(c in r for c in ".en") else r + ".0"


def c_array(name: str, a: np.ndarray, *, storage: str = "static const double") -> list[str]:
    """Lines declaring ``a`` (1-D or 2-D) as a C array; zero-size arrays give no lines."""
    a = np.asarray(a, dtype=float)
    if a.size == 0:
        return []
    if a.ndim == 1:
        body = ", ".join(c_double(v) for v in a)
        return [f"{storage} {name}[{a.shape[0]}] = {{{body}}};"]
    rows = [
        "    {" + ", ".join(c_double(v) for v in row) + "}" for row in a.reshape(a.shape[0], -1)
    ]
    return [f"{storage} {name}[{a.shape[0]}][{a.shape[1]}] = {{", ",\n".join(rows), "};"]


__all__ = ["c_array", "c_double", "c_identifier"]
