"""f06 real eigenvalue table and real eigenvector tables (guide §1, §2).

Both tables may be cut by page breaks. A continuation page repeats the title (and for
eigenvectors the ``EIGENVALUE =`` / ``CYCLES =`` lines); the rows then append to the
same (superelement, subcase, mode). Rows are split on whitespace. A line that starts like a
row but does not parse is an error at that line; any other line ends the block.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from acs.io.nastran._lines import MAX_ID, error, is_int_token, printed_float, printed_floats
from acs.io.nastran.f06_pages import F06Document
from acs.io.nastran.results import EigenvalueTable, Eigenvectors, ResultKey

TITLE_EIGENVALUES = "R E A L   E I G E N V A L U E S"
TITLE_EIGENVECTOR = "R E A L   E I G E N V E C T O R   N O ."
#: Point types of eigenvector rows: grid, scalar, extra, fluid/harmonic, free-surface, ...
_POINT_TYPES = frozenset("GSEHFML")
_PACKED_TYPES = frozenset("SE")


# ---------------------------------------------------------------------------------------------
# Eigenvalue table


@dataclass
class EigenvalueRows:
    """Rows of one key's eigenvalue table gathered over pages."""

    title_line: int
    rows: dict[int, tuple[int, list[float], int]] = field(default_factory=dict)


def parse_eigenvalues(doc: F06Document, t: int, store: dict[ResultKey, EigenvalueRows]) -> int:
    """Read the table whose title is on line ``t``; return the index of the next line."""
    key = doc.key(t)
    acc = store.get(key)
    if acc is None:
        acc = store[key] = EigenvalueRows(title_line=t)
    lines, n = doc.lines, len(doc.lines)
    i = t + 1
    while i < n:
        if doc.is_header[i]:
            i += 1
            continue
        tok = lines[i].split()
        if not tok or tok == ["0"] or tok[0] in ("MODE", "NO."):
            i += 1
            continue
        if len(tok) >= 2 and is_int_token(tok[0]) and is_int_token(tok[1]):
            if len(tok) != 7:
                raise error(
                    doc.source,
                    i + 1,
                    f"malformed eigenvalue row: expected mode, order and 5 numbers, got "
                    f"{len(tok)} fields",
                )
            try:
                values = printed_floats(tok[2:])
            except ValueError as exc:
                raise error(doc.source, i + 1, f"malformed eigenvalue row ({exc})") from None
            mode = int(tok[0])
            old = acc.rows.get(mode)
            if old is not None and old[1] != values:
                raise error(
                    doc.source,
                    i + 1,
                    f"mode {mode} is printed twice with different values (first at line "
                    f"{old[2] + 1})",
                )
            if old is None:
                acc.rows[mode] = (int(tok[1]), values, i)
            i += 1
            continue
        break
    return i


def finish_eigenvalues(doc: F06Document, store: dict[ResultKey, EigenvalueRows]) -> dict:
    """Turn gathered rows into :class:`EigenvalueTable` per key (keys with no rows dropped)."""
    out: dict[ResultKey, EigenvalueTable] = {}
    for key, acc in store.items():
        if not acc.rows:
            continue
        modes = list(acc.rows)
        vals = np.array([acc.rows[m][1] for m in modes])
        out[key] = EigenvalueTable(
            mode=np.array(modes),
            extraction_order=np.array([acc.rows[m][0] for m in modes]),
            eigenvalue=vals[:, 0],
            radians=vals[:, 1],
            cycles=vals[:, 2],
            generalised_mass=vals[:, 3],
            generalised_stiffness=vals[:, 4],
            source=doc.where(acc.title_line),
            row_sources=tuple(doc.where(acc.rows[m][2]) for m in modes),
        )
    return out


# ---------------------------------------------------------------------------------------------
# Eigenvector tables


@dataclass
class VectorBlock:
    """Rows of one mode gathered over pages; values converted page by page."""

    mode: int
    eigenvalue: float
    title_line: int
    ids: list[int] = field(default_factory=list)
    types: list[str] = field(default_factory=list)
    counts: list[int] = field(default_factory=list)
    chunks: list[np.ndarray] = field(default_factory=list)
    lines: list[int] = field(default_factory=list)


def _header_value(text: str, label: str) -> float | None:
    """The number after ``label =`` in ``text``, or None."""
    pos = text.find(label)
    if pos < 0:
        return None
    rest = text[pos + len(label) :].lstrip()
    if not rest.startswith("="):
        return None
    tok = rest[1:].split()
    if not tok:
        return None
    try:
        return printed_float(tok[0])
    except ValueError:
        return None


def parse_vector_block(
    doc: F06Document, t: int, store: dict[ResultKey, dict[int, VectorBlock]]
) -> int:
    """Read the eigenvector block titled on line ``t``; return the index of the next line."""
    lines, n = doc.lines, len(doc.lines)
    title = lines[t]
    tail = title[title.find(TITLE_EIGENVECTOR) + len(TITLE_EIGENVECTOR) :].split()
    if len(tail) != 1 or not is_int_token(tail[0]):
        raise error(
            doc.source, t + 1, f"eigenvector title without a mode number: {title.strip()!r}"
        )
    mode = int(tail[0])
    eigenvalue = None
    for back in (1, 2):
        if t - back >= 0 and "EIGENVALUE" in lines[t - back]:
            eigenvalue = _header_value(lines[t - back], "EIGENVALUE")
            break
    eig = float("nan") if eigenvalue is None else eigenvalue
    key = doc.key(t)
    blocks = store.setdefault(key, {})
    blk = blocks.get(mode)
    if blk is None:
        blk = blocks[mode] = VectorBlock(mode=mode, eigenvalue=eig, title_line=t)
    elif eigenvalue is not None and not np.isnan(blk.eigenvalue) and eigenvalue != blk.eigenvalue:
        raise error(
            doc.source,
            t + 1,
            f"eigenvector {mode} continues with eigenvalue {eigenvalue:.6e}, but it started "
            f"with {blk.eigenvalue:.6e} at line {blk.title_line + 1}",
        )
    ids, types, counts, row_lines = blk.ids, blk.types, blk.counts, blk.lines
    tokens: list[str] = []
    first_row = len(row_lines)
    add_id, add_type, add_count, add_tokens, add_line = (
        ids.append,
        types.append,
        counts.append,
        tokens.extend,
        row_lines.append,
    )
    is_header = doc.is_header
    pad = ("0",) * 6
    i = t + 1
    while i < n:
        tok = lines[i].split()
        nt = len(tok)
        if nt >= 3 and tok[1] in _POINT_TYPES and tok[0].isdecimal():
            if not is_int_token(tok[0]):
                raise error(doc.source, i + 1, f"point id {tok[0][:24]!r} is not a Nastran id "
                            f"(an integer up to {MAX_ID})")  # fmt: skip
            k = nt - 2
            if k != 6 and (k > 6 or tok[1] not in _PACKED_TYPES):
                raise error(
                    doc.source,
                    i + 1,
                    f"malformed eigenvector row: a {tok[1]} point needs 6 components, got {k}",
                )
            add_id(int(tok[0]))
            add_type(tok[1])
            add_count(k)
            add_tokens(tok[2:])
            if k < 6:
                add_tokens(pad[k:])
            add_line(i)
            i += 1
            continue
        if not tok or is_header[i] or tok[0] == "POINT" or tok == ["0"]:
            i += 1
            continue
        break
    if tokens:
        blk.chunks.append(_values(doc, tokens, row_lines[first_row:]))
    return i


def _values(doc: F06Document, tokens: list[str], row_lines: list[int]) -> np.ndarray:
    """(rows, 6) values of rows' tokens; on a bad number, an error at its line."""
    try:
        vals = np.array(tokens, dtype=np.float64).reshape(-1, 6)
        if np.all(np.isfinite(vals)):
            return vals
    except ValueError:
        pass
    out = np.empty((len(row_lines), 6))
    for r, i in enumerate(row_lines):
        try:
            out[r] = printed_floats(tokens[6 * r : 6 * r + 6])
        except ValueError as exc:
            raise error(doc.source, i + 1, f"malformed eigenvector row ({exc})") from None
    return out


def _unpack(doc: F06Document, blk: VectorBlock) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Point ids, types and (p, 6) values with packed scalar-point rows unpacked."""
    vals = np.concatenate(blk.chunks) if blk.chunks else np.empty((0, 6))
    ids = np.array(blk.ids, dtype=np.int64)
    types = np.array(blk.types)
    packed = np.isin(types, list(_PACKED_TYPES))
    if not packed.any():
        return ids, types, vals
    out_ids: list[int] = []
    out_types: list[str] = []
    out_rows: list[np.ndarray] = []
    next_free = None
    for r, (pid, typ, k) in enumerate(zip(blk.ids, blk.types, blk.counts, strict=True)):
        if typ not in _PACKED_TYPES:
            out_ids.append(pid)
            out_types.append(typ)
            out_rows.append(vals[r])
            next_free = None
            continue
        if next_free is not None and pid < next_free:
            raise error(
                doc.source,
                blk.lines[r] + 1,
                f"scalar point row {pid} overlaps the previous row, which packs ids up to "
                f"{next_free - 1}",
            )
        for j in range(k):
            row = np.zeros(6)
            row[0] = vals[r, j]
            out_ids.append(pid + j)
            out_types.append(typ)
            out_rows.append(row)
        next_free = pid + k
    return np.array(out_ids, dtype=np.int64), np.array(out_types), np.array(out_rows)


def finish_vectors(doc: F06Document, store: dict[ResultKey, dict[int, VectorBlock]]) -> dict:
    """Turn gathered blocks into :class:`Eigenvectors` per key; all modes on one point list."""
    out: dict[ResultKey, Eigenvectors] = {}
    for key, blocks in store.items():
        first: tuple[np.ndarray, np.ndarray] | None = None
        first_blk: VectorBlock | None = None
        values = []
        for blk in blocks.values():
            if not blk.ids:
                raise error(doc.source, blk.title_line + 1, f"eigenvector {blk.mode} has no rows")
            ids, types, vals = _unpack(doc, blk)
            if first is None:
                first, first_blk = (ids, types), blk
                uniq, count = np.unique(ids, return_counts=True)
                if np.any(count > 1):
                    dup = int(uniq[count > 1][0])
                    raise error(
                        doc.source,
                        blk.title_line + 1,
                        f"eigenvector {blk.mode}: point {dup} is printed twice",
                    )
            elif not (np.array_equal(ids, first[0]) and np.array_equal(types, first[1])):
                assert first_blk is not None
                raise error(
                    doc.source,
                    blk.title_line + 1,
                    f"eigenvector {blk.mode} has {ids.size} points, but eigenvector "
                    f"{first_blk.mode} (line {first_blk.title_line + 1}) has {first[0].size}"
                    + (" (the same count, other ids)" if ids.size == first[0].size else "")
                    + ": truncated or mismatched tables",
                )
            values.append(vals)
        assert first is not None
        blist = list(blocks.values())
        out[key] = Eigenvectors(
            mode=np.array([b.mode for b in blist]),
            eigenvalue=np.array([b.eigenvalue for b in blist]),
            point_id=first[0],
            point_type=first[1],
            values=np.stack(values),
            source=doc.where(blist[0].title_line),
            mode_sources=tuple(doc.where(b.title_line) for b in blist),
        )
    return out
