"""Files of a design review: input hashes, ``margins.json`` and margin baselines.

A baseline (``designs/<name>.baseline.json`` by default, or the design's ``[check]
baseline``) is strict JSON::

    {"schema": "acs.baseline/1", "design": "seed_pd_notch", "acs_version": "0.1.0",
     "design_sha256": "...", "values": {"input.T_x.phase_margin_deg": 52.1, ...},
     "senses": {...}, "quantities": {...}}

Reading one checks the schema, that it belongs to the design and that every value is a
number (``"inf"``/``"-inf"`` allowed): anything else is an :class:`AcsInputError` naming the
file (exit 2). Only :func:`write_baseline` writes it, and only when asked
(``acs check --update-baseline``).
"""

from __future__ import annotations

import difflib
import hashlib
import json
import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from acs.design.spec import DesignSpec
from acs.errors import AcsInputError
from acs.review.baseline import DEFAULT_TOLERANCES, BaselineValues

BASELINE_SCHEMA = "acs.baseline/1"
#: Suffixes of the data files a model may name (hashed with the inputs).
DATA_SUFFIXES = (".npz", ".csv", ".json", ".f06", ".pch", ".punch", ".bdf", ".dat", ".op2")

__all__ = [
    "BASELINE_SCHEMA",
    "baseline_path",
    "file_sha256",
    "input_hashes",
    "read_baseline",
    "write_baseline",
    "write_json",
]


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _model_data_files(model: Path) -> list[Path]:
    """Data files a model file names (nodal NPZ/CSV, interface JSON, Nastran output)."""
    import tomllib

    try:
        doc = tomllib.loads(model.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    out = []

    def walk(v: object) -> None:
        if isinstance(v, dict):
            for x in v.values():
                walk(x)
        elif isinstance(v, list):
            for x in v:
                walk(x)
        elif isinstance(v, str) and v.lower().endswith(DATA_SUFFIXES):
            p = (model.parent / v).resolve()
            if p.is_file():
                out.append(p)

    walk(doc)
    return out


def input_hashes(spec: DesignSpec, extra: Iterable[Path] = ()) -> dict[str, str]:
    """SHA-256 of the design file, its model (and the model's data files), its scenarios."""
    files: list[Path] = []
    if spec.source is not None:
        files.append(Path(spec.source))
    files.append(spec.model_path)
    files += _model_data_files(spec.model_path)
    files += list(spec.scenario_paths) + list(extra)
    out: dict[str, str] = {}
    for p in files:
        p = Path(p)
        try:
            key = str(p.resolve().relative_to(Path.cwd().resolve()))
        except ValueError:
            key = str(p)
        out[key] = file_sha256(p)
    return out


def baseline_path(spec: DesignSpec) -> Path:
    """The design's baseline: ``[check] baseline``, else ``<design file>.baseline.json``."""
    if spec.check.baseline is not None:
        return spec.check.baseline
    if spec.source is None:
        raise AcsInputError(f"design {spec.name!r}: no source file to put a baseline beside")
    src = Path(spec.source)
    return src.with_name(src.stem + ".baseline.json")


#: Top-level keys of a baseline document.
_BASELINE_KEYS = ("schema", "design", "acs_version", "design_sha256", "values", "senses",
                  "quantities")  # fmt: skip
#: Loop groups of the margin keys ``<group>.<loop>.<quantity>`` (requirements: ``req.<id>``).
_MARGIN_GROUPS = ("input", "output", "io", "flexible")


def _check_value_key(key: str, where: str) -> None:
    """A baseline key is ``req.<id>`` or ``<group>.<loop>.<quantity>`` with a known quantity."""
    parts = key.split(".")
    if len(parts) == 2 and parts[0] == "req" and parts[1]:
        return
    if (
        len(parts) == 3
        and parts[0] in _MARGIN_GROUPS
        and parts[1]
        and parts[2] in DEFAULT_TOLERANCES
    ):
        return
    hint = ""
    if len(parts) == 3 and parts[0] in _MARGIN_GROUPS:
        close = difflib.get_close_matches(parts[2], list(DEFAULT_TOLERANCES), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise AcsInputError(
        f"values: unknown key {key!r}{hint}; keys are req.<id> or "
        f"{'|'.join(_MARGIN_GROUPS)}.<loop>.<quantity>, quantity one of "
        f"{', '.join(DEFAULT_TOLERANCES)}",
        where=where,
    )


def _num(v: object, where: str, key: str) -> float:
    if isinstance(v, bool):
        raise AcsInputError(f"values.{key} must be a number, got {v!r}", where=where)
    if isinstance(v, float) and math.isnan(v):
        raise AcsInputError(
            f"values.{key} is NaN: a NaN baseline would disable this regression check "
            "(regenerate the baseline with acs check --update-baseline)",
            where=where,
        )
    if isinstance(v, int | float):
        return float(v)
    if v in ("inf", "-inf"):
        return math.inf if v == "inf" else -math.inf
    raise AcsInputError(f"values.{key} must be a number, got {v!r}", where=where)


def read_baseline(path: Path, *, design: str) -> BaselineValues:
    """Read and validate the baseline file ``path`` of the design named ``design``.

    Checks the schema (``acs.baseline/1``), the design name, the allowed top-level keys and
    that every value is a number (``"inf"``/``"-inf"`` allowed); the format is in the
    module docstring.

    Raises
    ------
    AcsInputError
        The file is missing, not JSON, or any of those checks fails (naming the file).
    """
    where = str(path)
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise AcsInputError("baseline file not found", where=where) from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise AcsInputError(f"cannot read as JSON ({exc})", where=where) from None
    if not isinstance(doc, dict):
        raise AcsInputError("a baseline must be a JSON object", where=where)
    if doc.get("schema") != BASELINE_SCHEMA:
        raise AcsInputError(
            f"schema {doc.get('schema')!r} is not a baseline this acs reads ({BASELINE_SCHEMA!r})",
            where=where,
        )
    if doc.get("design") != design:
        raise AcsInputError(
            f"baseline of design {doc.get('design')!r}, not {design!r}", where=where
        )
    for key in doc:
        if key not in _BASELINE_KEYS:
            close = difflib.get_close_matches(str(key), _BASELINE_KEYS, n=1)
            hint = (
                f" (did you mean {close[0]!r}?)"
                if close
                else f"; allowed: {', '.join(_BASELINE_KEYS)}"
            )
            raise AcsInputError(f"unknown key {key!r}{hint}", where=where)
    values = doc.get("values")
    if not isinstance(values, dict):
        raise AcsInputError("'values' must be an object of numbers", where=where)
    for k in values:
        _check_value_key(str(k), where)
    vals = {str(k): _num(v, where, str(k)) for k, v in values.items()}
    senses = doc.get("senses", {})
    quantities = doc.get("quantities", {})
    if not isinstance(senses, dict):
        raise AcsInputError("'senses' must map keys to 'min' or 'max'", where=where)
    for k, sense in senses.items():
        if sense not in ("min", "max"):
            raise AcsInputError(f"senses.{k} must be 'min' or 'max', got {sense!r}", where=where)
    if not isinstance(quantities, dict):
        raise AcsInputError("'quantities' must be an object", where=where)
    for name, table in (("senses", senses), ("quantities", quantities)):
        for k in table:
            if k not in values:
                raise AcsInputError(f"{name}: key {k!r} is not in 'values'", where=where)
    return BaselineValues(
        values=vals,
        senses={str(k): str(v) for k, v in senses.items()},
        quantities={str(k): str(v) for k, v in quantities.items()},
    )


def _strict(v: float) -> float | str:
    return ("inf" if v > 0 else "-inf") if math.isinf(v) else v


def write_baseline(
    path: Path, values: BaselineValues, *, design: str, version: str, design_sha256: str
) -> Path:
    doc = {
        "schema": BASELINE_SCHEMA,
        "design": design,
        "acs_version": version,
        "design_sha256": design_sha256,
        "values": {k: _strict(v) for k, v in sorted(values.values.items())},
        "senses": dict(sorted(values.senses.items())),
        "quantities": dict(sorted(values.quantities.items())),
    }
    return write_json(path, doc)


def write_json(path: Path, doc: Mapping[str, Any]) -> Path:
    """Write strict JSON (no NaN/inf literals) atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(doc, indent=2, allow_nan=False) + "\n"
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)
    return path
