"""Minimal reader for 32-bit Nastran OP2 files (no pyNastran: it pins numpy < 2).

Reads only what modal import needs:

* ``LAMA`` — real eigenvalue table;
* ``OUGV1``/``BOUGV1``/``OPHIG``/``BOPHIG`` with table code 7 — real eigenvectors (SORT1);
* ``OGPWG`` — grid point weight generator;
* the MEFFMASS matrices ``MPFACS``, ``MEFMASS``, ``MEFWTS``, ``RBMASSS``, ``EFMASSS``,
  ``EFMFACS``, ``EFMFSMS``.

File layout (Fortran sequential records, each framed by its byte length): a header
(``[3] date [7] 'NASTRAN FORT TAPE ID CODE - ' [2] label [-1] [0]``), then tables. A table
is ``[2] name [-1] [7] trailer [-2]`` followed by blocks; each block starts with a negative
marker and two integers and holds ``[n] data`` pairs; ``[0]`` ends the table, a final
``[0]`` the file. For matrices each block is one column, each data record a string
``irow, values...`` (type 1 = float32, type 2 = float64).
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from acs.errors import DataFileError
from acs.io.nastran.results import (
    EffectiveMassTables,
    EigenvalueTable,
    Eigenvectors,
    MassProperties,
    ResultKey,
    SolverResults,
)

_EIGENVECTOR_TABLES = {"OUGV1", "BOUGV1", "OPHIG", "BOPHIG", "OUGV1PAT", "OUG1"}
_MATRICES = {"MPFACS", "MEFMASS", "MEFWTS", "RBMASSS", "EFMASSS", "EFMFACS", "EFMFSMS"}
_POINT_TYPES = {1: "G", 2: "S", 3: "E", 7: "L"}


class _Records:
    """Fortran records of a byte string, with the reader's byte order."""

    def __init__(self, data: bytes, source: str) -> None:
        self.data, self.source, self.pos = data, source, 0
        if len(data) < 4:
            raise DataFileError("too short for an OP2 file", where=source)
        if struct.unpack("<i", data[:4])[0] == 4:
            self.end = "<"
        elif struct.unpack(">i", data[:4])[0] == 4:
            self.end = ">"
        else:
            raise DataFileError(
                "not a 32-bit OP2 file (64-bit and unformatted-other files are not supported; "
                "export the f06 or punch instead, see docs/nastran.md)",
                where=source,
            )

    def fail(self, message: str) -> DataFileError:
        return DataFileError(f"byte {self.pos}: {message}", where=self.source)

    def record(self) -> bytes:
        data, pos = self.data, self.pos
        if pos + 4 > len(data):
            raise self.fail("file ends inside the OP2 structure (truncated file?)")
        (n,) = struct.unpack(self.end + "i", data[pos : pos + 4])
        stop = pos + 4 + n
        if n < 0 or stop + 4 > len(data):
            raise self.fail("file ends inside a record (truncated file?)")
        (n2,) = struct.unpack(self.end + "i", data[stop : stop + 4])
        if n2 != n:
            raise self.fail(f"record length markers disagree ({n} vs {n2}): not an OP2 file?")
        self.pos = stop + 4
        return data[pos + 4 : stop]

    def int(self) -> int:
        rec = self.record()
        if len(rec) != 4:
            raise self.fail(f"expected a one-word record, got {len(rec)} bytes")
        return struct.unpack(self.end + "i", rec)[0]

    def at_end(self) -> bool:
        return self.pos >= len(self.data)


def read_op2(path: Path | str) -> SolverResults:
    """Read eigenvalues, eigenvectors, GPWG and MEFFMASS matrices of an OP2 file."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise DataFileError("file not found", where=str(path)) from None
    except OSError as exc:
        raise DataFileError(
            f"cannot read the file ({exc.strerror or exc})", where=str(path)
        ) from None
    return parse_op2(data, source=str(path))


def parse_op2(data: bytes, *, source: str = "<op2>") -> SolverResults:
    """Parse OP2 bytes; ``source`` names the file in messages."""
    rec = _Records(data, source)
    tables: list[tuple[str, list[int], list[list[bytes]]]] = []
    first = rec.int()
    if first == 3:  # header: date, tape code, label, -1, 0
        rec.record()
        rec.int()
        rec.record()
        rec.int()
        rec.record()
        if rec.int() != -1 or rec.int() != 0:
            raise rec.fail("malformed OP2 header")
        first = rec.int() if not rec.at_end() else 0
    while first != 0:
        if first != 2:
            raise rec.fail(f"expected a table name record, got the value {first}")
        name = rec.record().decode("latin-1").strip()
        if rec.int() != -1:
            raise rec.fail(f"table {name}: expected the -1 marker")
        rec.int()
        trailer = list(struct.unpack(rec.end + "7i", rec.record()[:28].ljust(28, b"\0")))
        blocks: list[list[bytes]] = []
        marker = rec.int()
        while True:
            if marker >= 0:
                raise rec.fail(f"table {name}: expected a block marker, got {marker}")
            rec.int()
            rec.int()
            block: list[bytes] = []
            value = rec.int()
            while value > 0:
                block.append(rec.record())
                value = rec.int()
            blocks.append(block)
            if value == 0:
                break
            marker = value
        tables.append((name, trailer, blocks))
        first = 0 if rec.at_end() else rec.int()
    return _interpret(tables, rec.end, source)


def _interpret(tables: list, end: str, source: str) -> SolverResults:
    eigenvalues: dict[ResultKey, EigenvalueTable] = {}
    vectors: dict[int, dict[int, tuple[float, np.ndarray]]] = {}
    masses: list[tuple[ResultKey, MassProperties]] = []
    matrices: dict[str, np.ndarray] = {}
    lama_subcase = 0
    for name, trailer, blocks in tables:
        where = f"{source}: table {name}"
        if name == "LAMA" and len(blocks) >= 3:
            lama_subcase, table = _lama(blocks, end, where)
            eigenvalues[ResultKey(0, lama_subcase or 1)] = table
        elif name in _EIGENVECTOR_TABLES:
            _eigenvectors(blocks[1:], end, where, vectors)
        elif name == "OGPWG" and len(blocks) >= 3 and len(blocks[2][0]) >= 78 * 4:
            masses.append((ResultKey(0, 1), _ogpwg(blocks, end, where)))
        elif name in _MATRICES:
            matrices[name] = _matrix(trailer, blocks, end, where)
    eigenvectors = {
        ResultKey(0, subcase): _subcase_vectors(subcase, by_mode, source)
        for subcase, by_mode in vectors.items()
    }
    meff = _meffmass(matrices, eigenvalues, source)
    return SolverResults(
        source=source,
        eigenvalues=eigenvalues,
        eigenvectors=eigenvectors,
        effective_mass={ResultKey(0, lama_subcase or 1): meff} if meff is not None else {},
        mass_properties=tuple(masses),
    )


def _lama(blocks: list[list[bytes]], end: str, where: str) -> tuple[int, EigenvalueTable]:
    """The LAMA table (real eigenvalues, 7 words a mode) and its subcase (0: none)."""
    ident = np.frombuffer(blocks[1][0], dtype=end + "i4")
    subcase = int(ident[3]) if ident.size > 3 else 0
    raw = blocks[2][0]
    if len(raw) % 28:
        raise DataFileError("eigenvalue records are not 7 words each", where=where)
    words = np.frombuffer(raw, dtype=end + "i4").reshape(-1, 7)
    reals = np.frombuffer(raw, dtype=end + "f4").reshape(-1, 7).astype(np.float64)
    return subcase, EigenvalueTable(
        mode=words[:, 0],
        extraction_order=words[:, 1],
        eigenvalue=reals[:, 2],
        radians=reals[:, 3],
        cycles=reals[:, 4],
        generalised_mass=reals[:, 5],
        generalised_stiffness=reals[:, 6],
        source=where,
        row_sources=tuple(f"{where} mode {m}" for m in words[:, 0]),
    )


def _ogpwg(blocks: list[list[bytes]], end: str, where: str) -> MassProperties:
    """The grid point weight generator table (78 words)."""
    v = np.frombuffer(blocks[2][0][: 78 * 4], dtype=end + "f4").astype(np.float64)
    return MassProperties(
        kind="GPWG",
        dof_set=None,
        reference_point=int(np.frombuffer(blocks[1][0], dtype=end + "i4")[3]),
        MO=v[:36].reshape(6, 6),
        S=v[36:45].reshape(3, 3),
        mass=v[45:57:4],
        cg=v[45:57].reshape(3, 4)[:, 1:],
        IS=v[57:66].reshape(3, 3),
        IQ=v[66:69],
        Q=v[69:78].reshape(3, 3),
        source=where,
    )


def _subcase_vectors(subcase: int, by_mode: dict, source: str) -> Eigenvectors:
    """The eigenvectors of one subcase (every mode over the same points)."""
    items = list(by_mode.items())
    ids = items[0][1][1][:, 0]
    for mode, (_, rows) in items:
        if not np.array_equal(rows[:, 0], ids):
            raise DataFileError(
                f"eigenvector {mode} has {rows.shape[0]} points, mode {items[0][0]} has {ids.size}",
                where=f"{source}: subcase {subcase}",
            )
    return Eigenvectors(
        mode=np.array([m for m, _ in items]),
        eigenvalue=np.array([v[0] for _, v in items]),
        point_id=ids.astype(np.int64),
        point_type=np.array([_POINT_TYPES.get(int(t), str(int(t))) for t in items[0][1][1][:, 1]]),
        values=np.stack([v[1][:, 2:] for _, v in items]),
        source=f"{source}: eigenvectors of subcase {subcase}",
        mode_sources=tuple(f"{source}: subcase {subcase} mode {m}" for m, _ in items),
    )


def _eigenvectors(blocks: list[list[bytes]], end: str, where: str, out: dict) -> None:
    """Append the (ident, data) record pairs of an OUG-type table to ``out``."""
    for b in range(0, len(blocks) - 1, 2):
        if not blocks[b] or not blocks[b + 1]:
            continue
        ident = np.frombuffer(blocks[b][0][: 146 * 4], dtype=end + "i4")
        if ident.size < 10:
            raise DataFileError("short identification record", where=where)
        approach, table_code, num_wide = ident[0] // 10, ident[1] % 1000, ident[9]
        if approach != 2 or table_code != 7:
            continue  # not real eigenvectors
        if ident[1] // 1000 not in (0, 1) or num_wide != 8:
            raise DataFileError(
                f"eigenvectors in SORT2 or complex form (num_wide {num_wide}) are not supported",
                where=where,
            )
        subcase, mode = int(ident[3]), int(ident[4])
        eig = float(np.frombuffer(blocks[b][0][20:24], dtype=end + "f4")[0])
        raw = b"".join(blocks[b + 1])
        if len(raw) % 32:
            raise DataFileError(f"mode {mode}: data not 8 words per point", where=where)
        words = np.frombuffer(raw, dtype=end + "i4").reshape(-1, 8)
        reals = np.frombuffer(raw, dtype=end + "f4").reshape(-1, 8).astype(np.float64)
        rows = np.column_stack([words[:, 0] // 10, words[:, 1], reals[:, 2:]])
        by_mode = out.setdefault(subcase, {})
        if mode in by_mode:
            old_eig, old = by_mode[mode]
            by_mode[mode] = (old_eig, np.vstack([old, rows]))
        else:
            by_mode[mode] = (eig, rows)


def _matrix(trailer: list[int], blocks: list[list[bytes]], end: str, where: str) -> np.ndarray:
    """Dense matrix from column blocks of ``irow, values...`` strings."""
    ncols, nrows, mtype = trailer[1], trailer[2], trailer[4]
    if mtype not in (1, 2) or ncols <= 0 or nrows <= 0:
        raise DataFileError(f"unsupported matrix type {mtype} ({nrows} x {ncols})", where=where)
    dtype, size = (end + "f4", 4) if mtype == 1 else (end + "f8", 8)
    out = np.zeros((nrows, ncols))
    columns = blocks[1:]  # blocks[0] holds the name record
    for c, column in enumerate(columns[:ncols]):
        for string in column:
            irow = struct.unpack(end + "i", string[:4])[0]
            vals = np.frombuffer(string[4 : 4 + size * ((len(string) - 4) // size)], dtype=dtype)
            if irow < 1 or irow - 1 + vals.size > nrows:
                raise DataFileError(f"column {c + 1}: rows out of range", where=where)
            out[irow - 1 : irow - 1 + vals.size, c] = vals
    return out


def _meffmass(matrices: dict, eigenvalues: dict, source: str) -> EffectiveMassTables | None:
    """MEFFMASS matrices as tables (the 5-row fraction matrices drop zero-mass directions)."""
    if "MPFACS" not in matrices and "MEFMASS" not in matrices:
        return None
    rb = matrices.get("RBMASSS")
    kept = None if rb is None else np.flatnonzero(np.diag(rb) != 0.0)

    def full(name: str) -> np.ndarray | None:
        mat = matrices.get(name)
        if mat is None:
            return None
        if mat.shape[0] == 6:
            return mat.T
        if kept is not None and mat.shape[0] == kept.size:
            wide = np.full((6, mat.shape[1]), np.nan)
            wide[kept] = mat
            return wide.T
        return None

    lama = next(iter(eigenvalues.values()), None)
    pf = full("MPFACS")
    n = pf.shape[0] if pf is not None else matrices["MEFMASS"].shape[1]
    total = full("EFMFSMS")
    return EffectiveMassTables(
        reference="ORIGIN OF BASIC COORDINATE SYSTEM (OP2 matrices)",
        total_fraction=None if total is None else total[0],
        effective_mass_matrix=matrices.get("EFMASSS"),
        rigid_body_mass=rb,
        mode=lama.mode if lama is not None and lama.n_modes == n else np.arange(1, n + 1),
        frequency_hz=lama.cycles if lama is not None and lama.n_modes == n else None,
        participation=pf,
        effective_mass=full("MEFMASS"),
        effective_weight=full("MEFWTS"),
        fraction=full("EFMFACS"),
        source=f"{source}: MEFFMASS matrices",
    )
