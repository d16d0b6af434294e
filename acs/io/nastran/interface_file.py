"""Interface (effective-mass) appendage data <-> JSON, for imports without eigenvectors.

The layout is the model file's ``interface_file`` (docs/model-format.md §6.4-6.5): one JSON
object, SI units, appendage axes, about the interface point.

=====================  ===========  ==============================================
key                    shape        meaning
=====================  ===========  ==============================================
``mass_kg``            number       kg
``first_moment_kgm``   3            ``m c`` about the interface, kg m
``inertia_kgm2``       3 x 3        about the interface, kg m^2
``modal_mass``         n x n        ``M_q`` (identity for mass-normalised modes)
``participation_t``    3 x n        ``P_t``, kg^(1/2)
``participation_r``    3 x n        ``P_r`` about the interface, kg^(1/2) m
``frequencies_hz``     n            cantilever frequencies, Hz
``damping``            n            modal damping ratios
=====================  ===========  ==============================================
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from acs.errors import DataFileError, ModelError
from acs.io.modal_data import INTERFACE_KEYS
from acs.model.spec import InterfaceModes


def write_interface_json(path: Path | str, modes: InterfaceModes) -> None:
    """Write ``modes`` as JSON (the caller decides whether ``path`` may be overwritten)."""
    doc = {
        "mass_kg": modes.mass,
        "first_moment_kgm": modes.S0.tolist(),
        "inertia_kgm2": modes.I0.tolist(),
        "modal_mass": modes.M_q.tolist(),
        "participation_t": modes.P_t.tolist(),
        "participation_r": modes.P_r.tolist(),
        "frequencies_hz": (modes.Omega / (2.0 * np.pi)).tolist(),
        "damping": modes.zeta.tolist(),
    }
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")


def read_interface_json(path: Path | str) -> InterfaceModes:
    """Read interface data written by :func:`write_interface_json`."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DataFileError("file not found", where=str(path)) from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise DataFileError(f"not a readable JSON file ({exc})", where=str(path)) from None
    if not isinstance(doc, dict):
        raise DataFileError("expected a JSON object", where=str(path))
    missing = [k for k in INTERFACE_KEYS if k not in doc]
    if missing:
        raise DataFileError(f"missing keys {missing}; have {sorted(doc)}", where=str(path))
    try:
        return InterfaceModes(
            mass=float(doc["mass_kg"]),
            S0=doc["first_moment_kgm"],
            I0=doc["inertia_kgm2"],
            M_q=doc["modal_mass"],
            P_t=doc["participation_t"],
            P_r=doc["participation_r"],
            Omega=2.0 * np.pi * np.asarray(doc["frequencies_hz"], dtype=float),
            zeta=doc["damping"],
        )
    except ModelError as exc:
        raise exc.located(str(path)) from None
    except (TypeError, ValueError) as exc:
        raise DataFileError(f"malformed values ({exc})", where=str(path)) from None
