"""Files of the controller export: JSON (with a schema), MATLAB ``.mat``, C headers.

The layout is :meth:`acs.export.discrete.ControllerExport.as_tree` (docs/flight-code.md):

* JSON: every array is ``{"shape": [..], "data": [..]}``, ``data`` row-major (C order);
  a non-finite number (an absent bound, ``inf``) is ``null``. Schema:
  ``acs/export/controller_export.schema.json`` (:func:`schema`), checked by
  :func:`acs.io.json_schema.validate`.
* ``.mat`` (``scipy.io.savemat``, MATLAB 5 format): the top-level keys are variables, the
  nested ones structs (``state_space.A``, ``pd.sos.x``, ...), lists of names cell arrays.
* constants header: ``#define`` for scalars, ``static const double`` arrays (row-major,
  ``[rows][cols]``) with ``_ROWS``/``_COLS`` macros, all named ``<PREFIX>_<PATH>``; a
  zero-size array is only its macros (C99 has no empty arrays).

Numbers are written with 17 significant digits (``repr``): each double round-trips exactly.
Existing files are replaced only with ``force`` or under a ``reports/`` folder.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from acs.errors import AcsInputError
from acs.export.c_literals import c_array, c_double, c_identifier

if TYPE_CHECKING:
    from acs.export.discrete import ControllerExport

__all__ = [
    "FORMATS",
    "export_contents",
    "header_text",
    "json_text",
    "read_json",
    "schema",
    "write_files",
    "mat_bytes",
]

SCHEMA_PATH = Path(__file__).resolve().parent.parent / "export" / "controller_export.schema.json"


def schema() -> dict[str, Any]:
    """The JSON schema of the export (a dict)."""
    return dict(json.loads(SCHEMA_PATH.read_text(encoding="utf-8")))


def _json_value(v: Any) -> Any:
    if isinstance(v, Mapping):
        return {str(k): _json_value(x) for k, x in v.items()}
    if isinstance(v, np.ndarray):
        a = np.asarray(v, dtype=float)
        data = [float(x) if math.isfinite(x) else None for x in a.ravel(order="C")]
        return {"shape": list(a.shape), "data": data}
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, (list, tuple)):
        return [_json_value(x) for x in v]
    return v


def json_text(tree: Mapping[str, Any]) -> str:
    """The export tree as JSON text, with ``"$schema": "controller_export.schema.json"``.

    Arrays become ``{"shape": [..], "data": [..]}`` (row-major), non-finite numbers
    ``null``; indented by one space, ending with a newline.
    """
    doc = {"$schema": "controller_export.schema.json", **_json_value(tree)}
    return json.dumps(doc, indent=1, allow_nan=False) + "\n"


def read_json(text: str, *, where: str = "<json>") -> dict[str, Any]:
    """Parse an export JSON back into the tree (arrays as ndarray; ``null`` -> ``inf``)."""
    try:
        doc = json.loads(text)
    except ValueError as exc:
        raise AcsInputError(f"not JSON ({exc})", where=where) from None

    def back(v: Any, path: str) -> Any:
        if isinstance(v, dict) and set(v) == {"shape", "data"}:
            shape = tuple(int(n) for n in v["shape"])
            if math.prod(shape) != len(v["data"]):
                raise AcsInputError(
                    f"{path}: {len(v['data'])} numbers for shape {list(shape)}", where=where
                )
            data = [math.inf if x is None else float(x) for x in v["data"]]
            return np.array(data, dtype=float).reshape(shape)
        if isinstance(v, dict):
            return {k: back(x, f"{path}.{k}") for k, x in v.items()}
        return v

    return dict(back(doc, "$"))


def mat_bytes(tree: Mapping[str, Any]) -> bytes:
    """The bytes of a MATLAB 5 ``.mat`` file (``scipy.io.savemat``) holding the tree.

    Top-level keys become variables, nested mappings structs, lists of strings cell
    arrays, other lists double arrays and booleans ``uint8``; 1-D arrays are columns.
    """
    import io

    import scipy.io  # type: ignore[import-untyped]

    def conv(v: Any) -> Any:
        if isinstance(v, Mapping):
            return {str(k): conv(x) for k, x in v.items()}
        if isinstance(v, list) and all(isinstance(x, str) for x in v):
            cell = np.empty((len(v),), dtype=object)
            for i, x in enumerate(v):
                cell[i] = x
            return cell
        if isinstance(v, list):
            return np.asarray(v, dtype=float)
        if isinstance(v, bool):
            return np.uint8(v)
        return v

    buf = io.BytesIO()
    scipy.io.savemat(buf, {k: conv(v) for k, v in tree.items()}, oned_as="column")
    return buf.getvalue()


def header_text(tree: Mapping[str, Any], *, prefix: str) -> str:
    """A C header (include guard ``<PREFIX>_CONSTANTS_H``) of every constant of the tree.

    Scalars are ``#define <PREFIX>_<PATH>``, arrays ``static const double`` with
    ``_ROWS``/``_COLS`` macros, lists of names a ``_COUNT`` macro and a comment; the
    layout is in the module docstring.

    Raises
    ------
    AcsInputError
        A value of a type the header cannot hold.
    """
    P = c_identifier(prefix).upper()
    guard = f"{P}_CONSTANTS_H"
    out = [
        f"/* Controller constants of design {tree.get('name')!s}: generated by acs export. */",
        "/* Layout and units: docs/flight-code.md. Arrays are row-major [rows][cols]. */",
        f"#ifndef {guard}",
        f"#define {guard}",
        "#include <math.h> /* HUGE_VAL: an absent bound */",
        "",
    ]
    _emit(tree, P, out)
    out += ["", f"#endif /* {guard} */", ""]
    return "\n".join(out)


def _emit(tree: Mapping[str, Any], prefix: str, out: list[str]) -> None:
    for k, v in tree.items():
        name = f"{prefix}_{c_identifier(str(k)).upper()}"
        if isinstance(v, Mapping):
            _emit(v, name, out)
        elif isinstance(v, np.ndarray):
            a = v.reshape(v.shape[0], -1) if v.ndim > 2 else v
            out.append(f"#define {name}_ROWS {a.shape[0]}")
            if a.ndim == 2:
                out.append(f"#define {name}_COLS {a.shape[1]}")
            out += c_array(name, a)
        elif isinstance(v, bool):
            out.append(f"#define {name} {int(v)}")
        elif isinstance(v, int):
            out.append(f"#define {name} {v}")
        elif isinstance(v, float):
            out.append(f"#define {name} ({c_double(v)})")
        elif isinstance(v, str):
            out.append(f"/* {name}: {v.replace('*/', '* /')} */")
        elif isinstance(v, list) and all(isinstance(x, str) for x in v):
            out.append(f"#define {name}_COUNT {len(v)}")
            out.append(f"/* {name}: {', '.join(v)} */")
        elif isinstance(v, list):
            out += [f"#define {name}_COUNT {len(v)}"] + c_array(name, np.asarray(v, float))
        else:
            raise AcsInputError(f"header: cannot write {name} of type {type(v).__name__}")


def write_files(
    files: Mapping[str, str | bytes], out_dir: Path, *, force: bool = False
) -> list[Path]:
    """Write ``{file name: text}`` into ``out_dir`` (created); refuses to replace a file
    outside ``reports/`` without ``force``."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise AcsInputError(f"--out {out_dir} is not a folder")
    generated = "reports" in out_dir.resolve().parts
    paths = [out_dir / n for n in files]
    for p in paths:
        if p.exists() and not (force or generated):
            raise AcsInputError(f"--out: {p} exists; pass --force to overwrite it")
    out_dir.mkdir(parents=True, exist_ok=True)
    for p, body in zip(paths, files.values(), strict=True):
        tmp = p.with_name(p.name + ".tmp")
        if isinstance(body, bytes):
            tmp.write_bytes(body)
        else:
            tmp.write_text(body, encoding="utf-8")
        tmp.replace(p)
    return paths


#: ``--format`` choices of ``acs export``.
FORMATS = ("json", "mat", "h", "c", "c-sections")


def export_contents(export: ControllerExport, formats: tuple[str, ...]) -> dict[str, str | bytes]:
    """``{file name: content}`` of ``export`` in ``formats`` (:data:`FORMATS`): ``json`` ->
    ``controller.json``, ``mat`` -> ``controller.mat``, ``h`` -> ``<p>_constants.h``, ``c``
    -> the C library ``<p>.c`` + ``<p>.h`` (:mod:`acs.export.ccode`), ``c-sections`` -> the
    structured PD + sections C ``<p>_sos.c`` + ``<p>_sos.h`` (PD/PID family only)."""
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        raise AcsInputError(f"--format {bad[0]!r}: expected one of {', '.join(FORMATS)}")
    tree = export.as_tree()
    prefix = c_identifier(export.name).lower()
    out: dict[str, str | bytes] = {}
    if "json" in formats:
        out["controller.json"] = json_text(tree)
    if "mat" in formats:
        out["controller.mat"] = mat_bytes(tree)
    if "h" in formats:
        out[f"{prefix}_constants.h"] = header_text(tree, prefix=prefix)
    if "c" in formats:
        from acs.export.ccode import c_library

        out.update(c_library(export))
    if "c-sections" in formats:
        from acs.export.ccode import sections_c_library

        out.update(sections_c_library(export))
    return out
