"""Design outputs: ``design.json`` (the design summary) and ``compensator.npz`` (the
discrete compensator), written by :func:`write_design_outputs`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

__all__ = ["write_design_outputs"]


def write_design_outputs(
    summary: Mapping[str, object],
    compensator: object,
    out_dir: Path,
    *,
    force: bool = False,
    inputs: tuple = (),
) -> list[Path]:
    """Write ``design.json`` (the summary) and ``compensator.npz`` (``A, B, C, D, dt`` and
    the input/output/state names of the discrete compensator) into ``out_dir``.

    Existing files are replaced only with ``force`` or inside the project's own
    ``reports/`` folder (beside the ``inputs``: :func:`acs.io.atomic.in_project_reports`).
    Both files appear together or not at all (:class:`acs.io.atomic.ResultSet`).
    """
    import json

    from acs.io.atomic import ResultSet, check_output_folder

    out_dir = Path(out_dir)
    files = [out_dir / "design.json", out_dir / "compensator.npz"]
    check_output_folder(out_dir, force=force, names=DESIGN_FILES, inputs=inputs)
    with ResultSet() as rs:
        rs.path(files[0]).write_text(
            json.dumps(_jsonable(summary), indent=2) + "\n", encoding="utf-8"
        )
        _save_compensator(rs.path(files[1]), compensator)
    return files


#: The files ``acs design`` writes into its output folder.
DESIGN_FILES = ("design.json", "compensator.npz")


def _save_compensator(path: Path, compensator: object) -> None:
    sys = compensator
    np.savez(
        path,
        A=np.asarray(sys.A),  # type: ignore[attr-defined]
        B=np.asarray(sys.B),  # type: ignore[attr-defined]
        C=np.asarray(sys.C),  # type: ignore[attr-defined]
        D=np.asarray(sys.D),  # type: ignore[attr-defined]
        dt=float(sys.dt),  # type: ignore[attr-defined]
        inputs=np.array(sys.input_labels),  # type: ignore[attr-defined]
        outputs=np.array(sys.output_labels),  # type: ignore[attr-defined]
        states=np.array(sys.state_labels),  # type: ignore[attr-defined]
    )


def _jsonable(o: object) -> object:
    """Plain JSON (non-finite floats -> None, numpy -> Python)."""
    if isinstance(o, Mapping):
        return {str(k): _jsonable(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [_jsonable(v) for v in o]
    if isinstance(o, np.ndarray):
        return _jsonable(o.tolist())
    if isinstance(o, np.generic):
        return _jsonable(o.item())
    if isinstance(o, float):
        return o if math.isfinite(o) else None
    return o
