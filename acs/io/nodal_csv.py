"""Nodal modal data as CSV (layout in ``docs/model-format.md``) and checked file access.

CSV layout (SI units, appendage frame)::

    # frequencies_hz = 0.63, 4.4, 7.4        <- required header line, one value per mode
    # damping = 0.005, 0.005, 0.005          <- optional
    # generalised_masses = 2.0, 1.5, 0.7     <- optional: modes are divided by sqrt of these
    node_id,x_m,y_m,z_m,mass_kg,t1_mode1,t2_mode1,t3_mode1,t1_mode2,...
    1,0.0,0.0,0.0,0.8,0.0,0.0,0.0,...

Optional columns: the nodal rotary inertia ``jxx_kgm2, jyy_kgm2, jzz_kgm2, jxy_kgm2,
jxz_kgm2, jyz_kgm2`` (all six or none; tensor entries, ``J_xy = -sum m x y``) and rotations
``r1_modeK, r2_modeK, r3_modeK`` (for every mode or none). ``t``/``r`` = translation/rotation,
1-3 = appendage x, y, z. Other ``#`` lines are comments; a comment of the form
``# name = ...`` must name one of the header fields above.
"""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from acs.errors import DataFileError
from acs.io.nodal import nodal_from_arrays
from acs.io.toml_schema import did_you_mean
from acs.model.spec import DEFAULT_ZETA, NodalModes

__all__ = ["read_bytes", "read_nodal_csv", "read_text", "write_nodal_csv"]

FloatArray = NDArray[np.float64]


_CSV_NODE_COLUMNS = ("node_id", "x_m", "y_m", "z_m", "mass_kg")
#: Rotary-inertia tensor components (all six or none); ``jxy`` is the tensor entry
#: ``J_xy = -sum m x y``, as in the model file.
_CSV_J_COLUMNS = ("jxx_kgm2", "jyy_kgm2", "jzz_kgm2", "jxy_kgm2", "jxz_kgm2", "jyz_kgm2")
_CSV_J_INDEX = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))
_CSV_HEADER_FIELDS = ("frequencies_hz", "damping", "generalised_masses")
_CSV_MODE_COLUMN = re.compile(r"^([tr])([123])_mode([1-9][0-9]*)$")
_CSV_HEADER_LINE = re.compile(r"^#\s*([A-Za-z_][A-Za-z0-9_]*)\s*=(.*)$")


def read_nodal_csv(path: Path, *, default_zeta: float = DEFAULT_ZETA) -> NodalModes:
    """Read nodal modal data from the CSV layout of ``docs/model-format.md``.

    ``# frequencies_hz = f1, f2, ...`` header line (also ``damping``, ``generalised_masses``),
    then a header row ``node_id,x_m,y_m,z_m,mass_kg[,jxx_kgm2..jyz_kgm2],t1_mode1,t2_mode1,
    t3_mode1[,r1_mode1,r2_mode1,r3_mode1],t1_mode2,...`` and one row per node. Columns may
    come in any order; ``t``/``r`` = translation/rotation, 1-3 = appendage x, y, z.
    """
    path = Path(path)
    where = str(path)
    fields, body = _csv_split(read_text(path), where)
    if "frequencies_hz" not in fields:
        raise DataFileError("missing header line '# frequencies_hz = f1, f2, ...'", where=where)
    if not body:
        raise DataFileError("no column header row", where=where)
    rows = []
    for lineno, line in body:  # one row per line: no quoted line breaks in a numeric table
        try:
            rows.append(next(csv.reader([line]), []))
        except csv.Error as exc:  # e.g. a field over csv.field_size_limit()
            raise DataFileError(
                f"line {lineno}: not readable as CSV ({exc})", where=where
            ) from None
    header = [c.strip() for c in rows[0]]
    n = len(fields["frequencies_hz"])
    col = _csv_columns(header, n=n, where=where)
    if len(rows) < 2:
        raise DataFileError("no node rows after the column header", where=where)
    ids, values = _csv_values(rows, body, header, col, where)
    arrays: dict[str, np.ndarray] = {
        "node_ids": ids,
        "positions": values[:, [col["x_m"], col["y_m"], col["z_m"]]],
        "masses": values[:, col["mass_kg"]],
        "mode_shapes": _csv_modes(values, col, "t", n),
        "frequencies_hz": np.array(fields["frequencies_hz"]),
    }
    if "jxx_kgm2" in col:
        j = np.zeros((ids.size, 3, 3))
        for name, (a, b) in zip(_CSV_J_COLUMNS, _CSV_J_INDEX, strict=True):
            j[:, a, b] = j[:, b, a] = values[:, col[name]]
        arrays["rotary_inertia"] = j
    if "r1_mode1" in col:
        arrays["mode_rotations"] = _csv_modes(values, col, "r", n)
    for key in ("damping", "generalised_masses"):
        if key in fields:
            arrays[key] = np.array(fields[key])
    return nodal_from_arrays(arrays, where=where, default_zeta=default_zeta)


def _csv_split(text: str, where: str) -> tuple[dict[str, list[float]], list[tuple[int, str]]]:
    """The ``# key = v1, v2`` header fields and the other non-empty lines (numbered)."""
    fields: dict[str, list[float]] = {}
    body: list[tuple[int, str]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s:
            continue
        if not s.startswith("#"):
            body.append((lineno, line))
            continue
        m = _CSV_HEADER_LINE.match(s)
        if not m:
            continue  # a comment
        key = m.group(1)
        if key not in _CSV_HEADER_FIELDS:
            raise DataFileError(
                f"line {lineno}: unknown header field {key!r}"
                f"{did_you_mean(key, _CSV_HEADER_FIELDS)}; allowed: "
                f"{', '.join(_CSV_HEADER_FIELDS)}",
                where=where,
            )
        if key in fields:
            raise DataFileError(f"line {lineno}: {key} given twice", where=where)
        # An empty list (``# frequencies_hz =``) is a rigid appendage: no modes.
        cells = [c.strip() for c in m.group(2).split(",")] if m.group(2).strip() else []
        fields[key] = [_csv_float(c, f"line {lineno}: {key}", where) for c in cells]
    return fields, body


def _csv_values(
    rows: list[list[str]],
    body: list[tuple[int, str]],
    header: list[str],
    col: dict[str, int],
    where: str,
) -> tuple[np.ndarray, np.ndarray]:
    """Node ids and the ``(nodes, columns)`` values of the rows after the header."""
    n_nodes = len(rows) - 1
    ids = np.zeros(n_nodes, dtype=np.int64)
    values = np.zeros((n_nodes, len(header)))
    for r, (row, (lineno, _)) in enumerate(zip(rows[1:], body[1:], strict=True)):
        if len(row) != len(header):
            raise DataFileError(
                f"line {lineno}: expected {len(header)} values, got {len(row)}", where=where
            )
        for c, cell in enumerate(row):
            if c == col["node_id"]:
                ids[r] = _csv_int(cell.strip(), f"line {lineno}: node_id", where)
            else:
                values[r, c] = _csv_float(cell.strip(), f"line {lineno}: {header[c]}", where)
    return ids, values


def write_nodal_csv(path: Path, modes: NodalModes, *, generalised_masses: bool = False) -> None:
    """Write ``modes`` in the CSV layout (full float precision); the inverse of
    :func:`read_nodal_csv`."""
    n = modes.n_modes
    header = list(_CSV_NODE_COLUMNS)
    if modes.j is not None:
        header += _CSV_J_COLUMNS
    for k in range(1, n + 1):
        header += [f"t{a}_mode{k}" for a in (1, 2, 3)]
        if modes.phi_r is not None:
            header += [f"r{a}_mode{k}" for a in (1, 2, 3)]
    lines = [
        "# acs nodal modes (docs/model-format.md), SI units, appendage frame",
        "# frequencies_hz = " + ", ".join(repr(float(f)) for f in modes.Omega / (2 * np.pi)),
        "# damping = " + ", ".join(repr(float(z)) for z in modes.zeta),
    ]
    if generalised_masses:
        gm = np.diag(modes.modal_mass())
        lines.append("# generalised_masses = " + ", ".join(repr(float(g)) for g in gm))
    lines.append(",".join(header))
    for i, node in enumerate(modes.node_ids):
        row: list[float] = [*modes.r[i], modes.m[i]]
        if modes.j is not None:
            row += [modes.j[i, a, b] for a, b in _CSV_J_INDEX]
        for k in range(n):
            row += list(modes.phi_t[i, :, k])
            if modes.phi_r is not None:
                row += list(modes.phi_r[i, :, k])
        lines.append(",".join([str(int(node))] + [repr(float(v)) for v in row]))
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


def _csv_columns(header: list[str], *, n: int, where: str) -> dict[str, int]:
    """Map column name -> index, checking names, duplicates and completeness."""
    col: dict[str, int] = {}
    mode_cols: set[tuple[str, int]] = set()
    known = _CSV_NODE_COLUMNS + _CSV_J_COLUMNS + ("t1_mode1", "r1_mode1")
    for c, name in enumerate(header):
        if name in col:
            raise DataFileError(f"column {name!r} appears twice", where=where)
        m = _CSV_MODE_COLUMN.match(name)
        if m:
            k = int(m.group(3))
            if k > n:
                raise DataFileError(
                    f"column {name!r} but frequencies_hz has {n} values", where=where
                )
            mode_cols.add((m.group(1), k))
        elif name not in known:
            raise DataFileError(f"unknown column {name!r}{did_you_mean(name, known)}", where=where)
        col[name] = c
    missing = [k for k in _CSV_NODE_COLUMNS if k not in col]
    has_j = [k for k in _CSV_J_COLUMNS if k in col]
    if has_j and len(has_j) != len(_CSV_J_COLUMNS):
        missing += [k for k in _CSV_J_COLUMNS if k not in col]
    kinds = ("t", "r") if any(kind == "r" for kind, _ in mode_cols) else ("t",)
    missing += [
        f"{kind}{a}_mode{k}"
        for kind in kinds
        for k in range(1, n + 1)
        for a in (1, 2, 3)
        if f"{kind}{a}_mode{k}" not in col
    ]
    if missing:
        more = f" and {len(missing) - 6} more" if len(missing) > 6 else ""
        raise DataFileError(f"missing columns {missing[:6]}{more}", where=where)
    return col


def _csv_modes(values: FloatArray, col: dict[str, int], kind: str, n: int) -> FloatArray:
    idx = [[col[f"{kind}{a}_mode{k}"] for k in range(1, n + 1)] for a in (1, 2, 3)]
    return values[:, np.array(idx, dtype=np.int64).reshape(3, n)]  # (N, 3, n)


def _csv_float(cell: str, name: str, where: str) -> float:
    try:
        x = float(cell)
    except ValueError:
        raise DataFileError(f"{name}: expected a number, got {cell!r}", where=where) from None
    if not math.isfinite(x):
        raise DataFileError(f"{name}: must be finite, got {cell!r}", where=where)
    return x


def _csv_int(cell: str, name: str, where: str) -> int:
    try:
        value = int(cell)
    except ValueError:
        raise DataFileError(f"{name}: expected an integer, got {cell!r}", where=where) from None
    if not -(2**63) <= value < 2**63:
        raise DataFileError(f"{name}: out of range, got {cell!r}", where=where)
    return value


# ----------------------------------------------------------------------------- file access


def read_bytes(path: Path) -> bytes:
    """The file's bytes; :class:`DataFileError` naming the path if it cannot be read."""
    try:
        return path.read_bytes()
    except FileNotFoundError:
        raise DataFileError("file not found", where=str(path)) from None
    except IsADirectoryError:
        raise DataFileError("is a directory, not a file", where=str(path)) from None
    except OSError as exc:
        raise DataFileError(f"cannot read ({exc.strerror or exc})", where=str(path)) from None
    except ValueError as exc:  # e.g. an embedded NUL character in the path
        raise DataFileError(f"invalid path ({exc})", where=repr(str(path))) from None


def read_text(path: Path) -> str:
    """The file as UTF-8 text; :class:`DataFileError` naming the path otherwise."""
    raw = read_bytes(path)
    try:
        return raw.decode("utf-8-sig")  # tolerate the BOM spreadsheets write
    except UnicodeDecodeError as exc:
        raise DataFileError(
            f"not a UTF-8 text file (undecodable byte at offset {exc.start})", where=str(path)
        ) from None
