"""Run outputs of the verification engine: a :class:`SimulationResult` as CSV, NPZ and JSON.

:func:`write_result` writes ``<stem>.csv``, ``<stem>.npz`` and ``<stem>.json`` into a folder
and never overwrites an existing file.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from acs.errors import AcsInputError
from acs.io.atomic import ResultSet
from acs.verify.result import SimulationResult

__all__ = ["write_result"]


def write_result(result: SimulationResult, out_dir: Path, *, stem: str | None = None) -> list[Path]:
    """Write ``<stem>.csv`` (named columns, SI), ``<stem>.npz`` (``data``, ``names``,
    ``units``) and ``<stem>.json`` (metrics, checks, events, info) into ``out_dir``.

    Never overwrites: an existing file is an error (:class:`acs.errors.AcsInputError`).
    """
    out_dir = Path(out_dir)
    paths = result_paths(out_dir, stem or result.scenario)
    existing = [str(p) for p in paths if p.exists()]
    if existing:
        raise AcsInputError(f"refusing to overwrite {', '.join(existing)}")
    with ResultSet() as rs:  # the three files appear together or not at all
        csv_tmp, npz_tmp, json_tmp = (rs.path(p) for p in paths)
        with csv_tmp.open("w", newline="", encoding="utf-8") as fh:
            csv.writer(fh).writerow(result.names)
            np.savetxt(fh, result.data, delimiter=",", fmt="%.17g")
        with npz_tmp.open("wb") as fh:
            np.savez(
                fh, data=result.data, names=np.array(result.names), units=np.array(result.units)
            )
        with json_tmp.open("w", encoding="utf-8") as fh:
            json.dump(result.summary(), fh, indent=2, default=str)
            fh.write("\n")
    return paths


def result_paths(out_dir: Path, stem: str) -> list[Path]:
    """The files :func:`write_result` writes for ``stem`` (checked before a flight)."""
    return [Path(out_dir) / f"{stem}{ext}" for ext in (".csv", ".npz", ".json")]
