"""f06 grid point weight generator and WEIGHTCHECK output (guide §5).

Layout after the title: optional ``DEGREES OF FREEDOM SET = G``, ``REFERENCE POINT = n``,
``M O`` with six ``*``-bracketed rows, ``S`` (3 rows), the ``MASS AXIS SYSTEM (S)`` table
(rows X, Y, Z: mass and three C.G. coordinates), ``I(S)`` (3 rows), ``I(Q)`` (3 rows, one
value each) and ``Q`` (3 rows).

NX prints the weight check of a reduced set (N, F, A, ...) with the ``M O`` matrix only,
followed by a ``CHANGE WITH RESPECT TO G-SET RIGID BODY MASS/WEIGHT`` block of six
``*``-bracketed rows holding one percentage each (``0 %``). Such a block is read as a
:class:`MassProperties` whose S, mass, C.G. and inertia entries are NaN: the importer takes
the mass properties from the G set (or the GPWG) and never from a reduced set.
"""

from __future__ import annotations

import numpy as np

from acs.errors import DataFileError
from acs.io.nastran._lines import error, is_int_token, printed_floats
from acs.io.nastran.f06_pages import F06Document
from acs.io.nastran.results import MassProperties

TITLE_GPWG = "O U T P U T   F R O M   G R I D   P O I N T   W E I G H T   G E N E R A T O R"
TITLE_WEIGHTCHECK = "O U T P U T   F R O M   W E I G H T   C H E C K"
#: How many lines a label may lag behind the previous part before the table is malformed.
_MAX_GAP = 6


class _Cursor:
    """Walks content lines (page headers and blank lines skipped)."""

    def __init__(self, doc: F06Document, i: int, title_line: int, what: str) -> None:
        self.doc, self.i, self.title_line, self.what = doc, i, title_line, what

    def next(self) -> tuple[int, str]:
        doc = self.doc
        while self.i < len(doc.lines):
            i = self.i
            self.i += 1
            if doc.is_header[i]:
                continue
            text = doc.lines[i][1:].strip()
            if text:
                return i, text
        raise error(
            doc.source,
            len(doc.lines),
            f"file ends inside the {self.what} that starts at line {self.title_line + 1}",
        )

    def find(self, label: str) -> tuple[int, str]:
        """Advance to the line whose text starts with ``label``."""
        for _ in range(_MAX_GAP):
            i, text = self.next()
            if text.startswith(label):
                return i, text
        raise error(
            self.doc.source,
            i + 1,
            f"expected {label!r} in the {self.what} that starts at line {self.title_line + 1}",
        )

    def peek(self) -> str:
        """The text of the next content line without consuming it (``""`` at the end)."""
        i = self.i
        try:
            return self.next()[1]
        except DataFileError:
            return ""
        finally:
            self.i = i

    def star_rows(self, count: int, width: int | None) -> np.ndarray:
        """``count`` rows ``* a b c ... *``; ``width`` numbers each (None: one, diagonal)."""
        rows = []
        for _ in range(count):
            i, text = self.next()
            if text.startswith("***"):
                i, text = self.next()
            if not (text.startswith("*") and text.endswith("*")):
                raise error(
                    self.doc.source, i + 1, f"expected a '* ... *' matrix row in the {self.what}"
                )
            try:
                vals = printed_floats(text.strip("*").split())
            except ValueError as exc:
                raise error(self.doc.source, i + 1, f"malformed matrix row ({exc})") from None
            if len(vals) != (1 if width is None else width):
                raise error(
                    self.doc.source,
                    i + 1,
                    f"matrix row of the {self.what} has {len(vals)} numbers, expected "
                    f"{1 if width is None else width}",
                )
            rows.append(vals)
        return np.array(rows)


def parse_mass_table(doc: F06Document, t: int, kind: str) -> tuple[MassProperties, int]:
    """Read the GPWG (``kind="GPWG"``) or weight check titled on line ``t``."""
    what = "grid point weight generator output" if kind == "GPWG" else "weight check output"
    cur = _Cursor(doc, t + 1, t, what)
    dof_set = None
    i, text = cur.next()
    if text.startswith("DEGREES OF FREEDOM SET"):
        dof_set = text.split("=")[-1].strip() or None
        i, text = cur.next()
    if not text.startswith("REFERENCE POINT"):
        raise error(doc.source, i + 1, f"expected 'REFERENCE POINT =' in the {what}")
    ref_tok = text.split("=")[-1].split()
    if len(ref_tok) < 1 or not is_int_token(ref_tok[0]):
        raise error(doc.source, i + 1, f"malformed reference point line: {text!r}")
    reference = int(ref_tok[0])
    cur.find("M O")
    MO = cur.star_rows(6, 6)
    if dof_set not in (None, "G") and not _is_label(cur.peek(), "S"):
        return _reduced_set(doc, cur, t, kind, dof_set, reference, MO), cur.i
    cur.find("S")
    S = cur.star_rows(3, 3)
    cur.find("DIRECTION")
    cur.find("MASS AXIS SYSTEM")
    mass, cg = np.empty(3), np.empty((3, 3))
    for k, axis in enumerate("XYZ"):
        i, text = cur.next()
        tok = text.split()
        if len(tok) != 5 or tok[0] != axis:
            raise error(doc.source, i + 1, f"expected the {axis} row of the mass axis table")
        try:
            vals = printed_floats(tok[1:])
        except ValueError as exc:
            raise error(doc.source, i + 1, f"malformed mass axis row ({exc})") from None
        mass[k], cg[k] = vals[0], vals[1:]
    cur.find("I(S)")
    IS = cur.star_rows(3, 3)
    cur.find("I(Q)")
    IQ = cur.star_rows(3, None)[:, 0]
    cur.find("Q")
    Q = cur.star_rows(3, 3)
    props = MassProperties(
        kind=kind,
        dof_set=dof_set,
        reference_point=reference,
        MO=MO,
        S=S,
        mass=mass,
        cg=cg,
        IS=IS,
        IQ=IQ,
        Q=Q,
        source=doc.where(t),
    )
    return props, cur.i


def _is_label(text: str, label: str) -> bool:
    return text == label or text.startswith(label + " ")


#: Title of the NX block that follows the M O matrix of a reduced-set weight check.
_CHANGE = "CHANGE WITH RESPECT TO G-SET"


def _reduced_set(
    doc: F06Document,
    cur: _Cursor,
    t: int,
    kind: str,
    dof_set: str,
    reference: int,
    MO: np.ndarray,
) -> MassProperties:
    """NX reduced-set block: ``M O`` then an optional percentage-change block (guide §5)."""
    if cur.peek().startswith(_CHANGE):
        cur.next()
        for _ in range(6):
            i, text = cur.next()
            if not (text.startswith("*") and text.endswith("*")):
                raise error(
                    doc.source,
                    i + 1,
                    f"expected a '* ... %  *' row of the {_CHANGE} block of the weight check "
                    f"output that starts at line {t + 1}",
                )
            try:
                printed_floats([tok for tok in text.strip("*").replace("%", " ").split()])
            except ValueError as exc:
                raise error(doc.source, i + 1, f"malformed percentage row ({exc})") from None
    nan3, nan33 = np.full(3, np.nan), np.full((3, 3), np.nan)
    return MassProperties(
        kind=kind,
        dof_set=dof_set,
        reference_point=reference,
        MO=MO,
        S=nan33,
        mass=nan3,
        cg=nan33,
        IS=nan33,
        IQ=nan3,
        Q=nan33,
        source=doc.where(t),
    )
