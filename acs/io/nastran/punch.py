"""Read real eigenvectors from a Nastran punch file (``.pch``, guide §3).

Fixed 80-column records; columns 73-80 hold a line counter and are cut off. Each mode is
preceded by a ``$`` header block (``$EIGENVECTOR``, ``$REAL OUTPUT``, ``$SUBCASE ID = n``,
``$EIGENVALUE = x  MODE = n``). A grid takes two records: ``id G T1 T2 T3`` and
``-CONT- R1 R2 R3``; a scalar or extra point one record with one value. Result blocks of
other kinds (displacements, forces, complex output) are skipped.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from acs.io.nastran._lines import error, is_int_token, printed_float, printed_floats, read_lines
from acs.io.nastran.results import EigenvalueTable, Eigenvectors, ResultKey, SolverResults

_RECORD = 72
_SUBCASE = re.compile(r"^\$SUBCASE ID\s*=\s*(\d+)")
_EIGENVALUE = re.compile(r"^\$EIGENVALUE\s*=\s*(\S+)\s+MODE\s*=\s*(\d+)")


def read_punch(path: Path | str) -> SolverResults:
    """Read the real eigenvectors (and their eigenvalues) of a punch file."""
    lines = read_lines(Path(path))
    return parse_punch(lines, source=str(path))


def parse_punch(lines: list[str], *, source: str = "<pch>") -> SolverResults:
    """Parse punch lines; ``source`` names the file in messages."""
    state = _PunchParser(source)
    for i, line in enumerate(lines):
        rec = line[:_RECORD]
        if rec.startswith("$"):
            state.header(rec.strip(), i)
        elif state.current is not None and rec.strip():
            state.record(rec, i)
    if state.pending is not None:
        raise error(
            source,
            state.pending[2] + 1,
            f"file ends before the -CONT- record of grid {state.pending[0]}",
        )
    return _results(state.modes, source, len(lines))


_Mode = tuple[float, int, list[int], list[str], list[list[float]]]


class _PunchParser:
    """The state of :func:`parse_punch` between records."""

    def __init__(self, source: str) -> None:
        self.source = source
        # (subcase) -> mode -> (eigenvalue, title line, ids, types, rows)
        self.modes: dict[int, dict[int, _Mode]] = {}
        self.kind = ""
        self.real = False
        self.subcase = 1
        self.current: _Mode | None = None
        self.pending: tuple[int, list[float], int] | None = None  # grid waiting for -CONT-

    def header(self, head: str, i: int) -> None:
        """A ``$`` line: the kind of data that follows, the subcase, a mode's eigenvalue."""
        source = self.source
        if self.pending is not None:
            raise error(source, self.pending[2] + 1, f"grid {self.pending[0]} has no -CONT- record")
        if head in ("$EIGENVECTOR", "$DISPLACEMENTS", "$VELOCITY", "$ACCELERATION") or (
            head.startswith("$ELEMENT") or head.startswith("$SPCF") or head.startswith("$OLOAD")
        ):
            self.kind, self.current = head, None
        elif head.startswith("$REAL"):
            self.real = head == "$REAL OUTPUT"
        elif head.startswith("$SUBCASE ID"):
            m = _SUBCASE.match(head)
            if m is None:
                raise error(source, i + 1, f"malformed subcase line {head!r}")
            self.subcase = int(m.group(1))
        elif head.startswith("$EIGENVALUE") and self.kind == "$EIGENVECTOR" and self.real:
            m = _EIGENVALUE.match(head)
            if m is None:
                raise error(source, i + 1, f"malformed eigenvalue line {head!r}")
            try:
                lam = printed_float(m.group(1))
            except ValueError:
                raise error(source, i + 1, f"malformed eigenvalue {m.group(1)!r}") from None
            mode = int(m.group(2))
            by_mode = self.modes.setdefault(self.subcase, {})
            if mode in by_mode:
                raise error(source, i + 1, f"mode {mode} of subcase {self.subcase} appears twice")
            self.current = by_mode[mode] = (lam, i, [], [], [])
        elif head.startswith("$TITLE"):
            self.kind, self.current = "", None

    def record(self, rec: str, i: int) -> None:
        """A data record of the current mode: a grid (then its -CONT-) or a scalar point."""
        source, current = self.source, self.current
        assert current is not None
        tok = rec.split()
        if tok[0] == "-CONT-":
            if self.pending is None:
                raise error(source, i + 1, "-CONT- record without a grid record before it")
            try:
                rot = printed_floats(tok[1:])
            except ValueError as exc:
                raise error(source, i + 1, f"malformed -CONT- record ({exc})") from None
            if len(rot) != 3:
                raise error(source, i + 1, f"-CONT- record needs R1 R2 R3, got {len(rot)} values")
            pid, trans, _ = self.pending
            current[2].append(pid)
            current[3].append("G")
            current[4].append(trans + rot)
            self.pending = None
            return
        if self.pending is not None:
            raise error(source, self.pending[2] + 1, f"grid {self.pending[0]} has no -CONT- record")
        if len(tok) < 3 or not is_int_token(tok[0]) or tok[1] not in ("G", "S", "E"):
            raise error(source, i + 1, f"malformed eigenvector record {rec.rstrip()!r}")
        try:
            vals = printed_floats(tok[2:])
        except ValueError as exc:
            raise error(source, i + 1, f"malformed eigenvector record ({exc})") from None
        if tok[1] == "G":
            if len(vals) != 3:
                raise error(source, i + 1, f"grid record needs T1 T2 T3, got {len(vals)} values")
            self.pending = (int(tok[0]), vals, i)
        else:
            if len(vals) != 1:
                raise error(source, i + 1, f"scalar point record needs 1 value, got {len(vals)}")
            current[2].append(int(tok[0]))
            current[3].append(tok[1])
            current[4].append(vals + [0.0] * 5)


def _results(modes: dict, source: str, n_lines: int) -> SolverResults:
    eigenvalues: dict[ResultKey, EigenvalueTable] = {}
    eigenvectors: dict[ResultKey, Eigenvectors] = {}
    for subcase, by_mode in modes.items():
        key = ResultKey(0, subcase)
        items = list(by_mode.items())
        ref_mode, (_, ref_line, ref_ids, ref_types, _) = items[0]
        for mode, (_, line, ids, types, _) in items:
            if not ids:
                raise error(source, line + 1, f"eigenvector {mode} has no point records")
            if ids != ref_ids or types != ref_types:
                raise error(
                    source,
                    line + 1,
                    f"eigenvector {mode} has {len(ids)} points, but eigenvector {ref_mode} "
                    f"(line {ref_line + 1}) has {len(ref_ids)}: truncated or mismatched blocks",
                )
        if len(set(ref_ids)) != len(ref_ids):
            raise error(source, ref_line + 1, "a point is given twice in one eigenvector")
        lam = np.array([v[0] for _, v in items])
        omega = np.sqrt(np.abs(lam))
        eigenvalues[key] = EigenvalueTable(
            mode=np.array([m for m, _ in items]),
            extraction_order=np.array([m for m, _ in items]),
            eigenvalue=lam,
            radians=omega,
            cycles=omega / (2.0 * np.pi),
            generalised_mass=None,
            generalised_stiffness=None,
            source=f"{source}:{ref_line + 1}",
            row_sources=tuple(f"{source}:{v[1] + 1}" for _, v in items),
        )
        eigenvectors[key] = Eigenvectors(
            mode=np.array([m for m, _ in items]),
            eigenvalue=lam,
            point_id=np.array(ref_ids),
            point_type=np.array(ref_types),
            values=np.array([v[4] for _, v in items]),
            source=f"{source}:{ref_line + 1}",
            mode_sources=tuple(f"{source}:{v[1] + 1}" for _, v in items),
        )
    return SolverResults(
        source=source,
        eigenvalues=eigenvalues,
        eigenvectors=eigenvectors,
        effective_mass={},
        n_lines=n_lines,
    )
