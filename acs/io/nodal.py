"""Nodal modal data files (NPZ, CSV) <-> :class:`acs.model.spec.NodalModes`.

NPZ layout (SI units; arrays named exactly so):

=====================  ===========  ===============================================
key                    shape        meaning
=====================  ===========  ===============================================
``node_ids``           (N,) int     node identifiers
``positions``          (N, 3)       undeformed position from the interface, m
``masses``             (N,)         nodal mass, kg
``rotary_inertia``     (N, 3, 3)    optional: nodal rotary inertia, kg m^2
``mode_shapes``        (N, 3, n)    translations per unit modal coordinate
``mode_rotations``     (N, 3, n)    optional: rotations per unit modal coordinate
``frequencies_hz``     (n,)         cantilever frequencies, Hz
``damping``            (n,)         optional: modal damping ratios
``generalised_masses`` (n,)         optional: the modes are divided by sqrt of these
=====================  ===========  ===============================================

CSV layout: one row per node and mode block, see :func:`acs.io.nodal_csv.read_nodal_csv`.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

from acs.errors import DataFileError, ModelError
from acs.model.spec import DEFAULT_ZETA, NodalModes

_REQUIRED = ("node_ids", "positions", "masses", "mode_shapes", "frequencies_hz")
_OPTIONAL = ("rotary_inertia", "mode_rotations", "damping", "generalised_masses")


def read_nodal_npz(path: Path, *, default_zeta: float = DEFAULT_ZETA) -> NodalModes:
    """Read nodal modal data from an NPZ file (layout in the module docstring)."""
    path = Path(path)
    try:
        data = np.load(path, allow_pickle=False)
        if not isinstance(data, np.lib.npyio.NpzFile):
            raise DataFileError("not an NPZ archive (a plain .npy array?)", where=str(path))
        with data:
            arrays = {k: np.array(data[k]) for k in data.files}
    except FileNotFoundError as exc:
        raise DataFileError("file not found", where=str(path)) from exc
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise DataFileError(f"not a readable NPZ file ({exc})", where=str(path)) from exc
    return nodal_from_arrays(arrays, where=str(path), default_zeta=default_zeta)


def nodal_from_arrays(
    arrays: dict[str, np.ndarray], *, where: str, default_zeta: float = DEFAULT_ZETA
) -> NodalModes:
    """Build :class:`NodalModes` from named arrays, normalising by generalised masses."""
    missing = [k for k in _REQUIRED if k not in arrays]
    if missing:
        raise DataFileError(f"missing arrays {missing}; have {sorted(arrays)}", where=where)
    unknown = sorted(set(arrays) - set(_REQUIRED) - set(_OPTIONAL))
    if unknown:
        raise DataFileError(
            f"unknown arrays {unknown}; allowed {list(_REQUIRED + _OPTIONAL)}", where=where
        )
    _check_magnitudes(arrays, where)
    try:
        freqs = np.asarray(arrays["frequencies_hz"], dtype=float).reshape(-1)
        n = freqs.size
        zeta = arrays.get("damping")
        zeta = np.full(n, default_zeta) if zeta is None else np.asarray(zeta, float).reshape(-1)
        phi_t = np.asarray(arrays["mode_shapes"], dtype=float)
        phi_r = arrays.get("mode_rotations")
        phi_r = None if phi_r is None else np.asarray(phi_r, dtype=float)
        gm = arrays.get("generalised_masses")
        if gm is not None:
            gm = np.asarray(gm, dtype=float).reshape(-1)
            if gm.shape != (n,) or not np.all(np.isfinite(gm)) or np.any(gm <= 0.0):
                raise ModelError(
                    f"generalised_masses must be {n} positive numbers, got {gm.tolist()}"
                )
            from acs.io.plausibility import generalised_mass_warnings, warn

            warn(generalised_mass_warnings(gm, where))
            scale = 1.0 / np.sqrt(gm)
            if phi_t.ndim == 3 and phi_t.shape[2] == n:
                phi_t = phi_t * scale
            if phi_r is not None and phi_r.ndim == 3 and phi_r.shape[2] == n:
                phi_r = phi_r * scale
        ids = np.asarray(arrays["node_ids"])
        if not np.issubdtype(ids.dtype, np.integer):
            raise ModelError(f"node_ids must be integers, got dtype {ids.dtype}")
        return NodalModes(
            node_ids=ids,
            r=arrays["positions"],
            m=arrays["masses"],
            j=arrays.get("rotary_inertia"),
            phi_t=phi_t,
            phi_r=phi_r,
            Omega=2.0 * np.pi * freqs,
            zeta=zeta,
        )
    except ModelError as exc:
        raise exc.located(where) from None
    except (TypeError, ValueError) as exc:
        raise DataFileError(f"malformed arrays ({exc})", where=where) from None


def _check_magnitudes(arrays: dict[str, np.ndarray], where: str) -> None:
    """Every numeric array finite with |x| <= 1e100 (the model-file rule), named if not."""
    from acs.io.toml_schema import MAX_MAGNITUDE

    for name, arr in arrays.items():
        a = np.asarray(arr)
        if a.dtype.kind not in "fiub":
            raise DataFileError(f"array {name!r} must be numeric, got dtype {a.dtype}", where=where)
        if a.dtype.kind != "f":
            continue
        with np.errstate(invalid="ignore"):
            bad = ~np.isfinite(a)
            big = np.abs(np.where(bad, 0.0, a)) > MAX_MAGNITUDE
        for mask, rule in ((bad, "be finite"), (big, f"have |x| <= {MAX_MAGNITUDE:g}")):
            if np.any(mask):
                idx = tuple(int(i) for i in np.argwhere(mask)[0])
                raise ModelError(
                    f"{name} must {rule}, got {float(a[idx])!r} at index {idx}", where=where
                )


def write_nodal_npz(path: Path, modes: NodalModes, *, generalised_masses: bool = False) -> None:
    """Write ``modes`` as NPZ (never overwrites silently: caller decides the path)."""
    arrays: dict[str, np.ndarray] = {
        "node_ids": modes.node_ids,
        "positions": modes.r,
        "masses": modes.m,
        "mode_shapes": modes.phi_t,
        "frequencies_hz": modes.Omega / (2.0 * np.pi),
        "damping": modes.zeta,
    }
    if modes.j is not None:
        arrays["rotary_inertia"] = modes.j
    if modes.phi_r is not None:
        arrays["mode_rotations"] = modes.phi_r
    if generalised_masses:
        arrays["generalised_masses"] = np.diag(modes.modal_mass())
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, **arrays)
