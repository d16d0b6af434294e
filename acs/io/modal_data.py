"""Modal data of an appendage in a model file (``[appendage.modal_data]``, docs/model-format.md
§6): nodal files, the beam and panel generators, interface (effective-mass) data, rigid
parts; the mass-orthonormality check; inertia tensors as the model file gives them."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from acs.errors import DataFileError, ModelError
from acs.io.nodal import read_nodal_npz
from acs.io.nodal_csv import read_bytes, read_nodal_csv, read_text
from acs.io.toml_schema import MISSING, Table, show
from acs.model.spec import (
    InterfaceModes,
    NodalModes,
    check_inertia,
)

FloatArray = NDArray[np.float64]

#: Tolerance of the mass-orthonormality check, relative to the modal-mass diagonal.
ORTHONORMAL_RTOL = 1e-6
#: Sanity limits of the built-in FE generator (dense matrices: keeps a solve to seconds).
MAX_BEAM_ELEMENTS = 500
MAX_PANEL_NODES = 600
_SOURCES = ("file", "beam", "panel", "interface", "interface_file", "rigid")
#: Keys of a rigid appendage (mass, centre of mass, inertia about it; no modes).
_RIGID_KEYS = ("mass_kg", "com_m", "inertia_kgm2")
_BEAM_KEYS = (
    "length_m",
    "n_elements",
    "mass_per_length_kg_m",
    "EI_y_Nm2",
    "EI_z_Nm2",
    "GJ_Nm2",
    "EA_N",
    "polar_inertia_per_length_kgm",
    "tip_mass_kg",
    "tip_inertia_kgm2",
    "n_modes",
)
_PANEL_KEYS = (
    "length_m",
    "width_m",
    "root_offset_m",
    "areal_density_kg_m2",
    "D_Nm",
    "nu",
    "in_plane_EA_per_width_N_m",
    "n_x",
    "n_y",
    "n_modes",
)
#: Keys of an interface (effective-mass) description, inline or in JSON
#: (:mod:`acs.io.nastran.interface_file` writes the same format).
INTERFACE_KEYS = (
    "mass_kg",
    "first_moment_kgm",
    "inertia_kgm2",
    "modal_mass",
    "participation_t",
    "participation_r",
    "frequencies_hz",
    "damping",
)


def check_mass_orthonormal(modes: NodalModes, *, rtol: float = ORTHONORMAL_RTOL) -> None:
    """Raise :class:`ModelError` unless ``M_q = sum m_i A_i^T A_i (+ rotary terms) = I``.

    The error of pair ``(i, j)`` is ``|M_ij| / sqrt(M_ii M_jj)`` off the diagonal and
    ``|M_ii - 1|`` on it; the worst pair (1-based mode numbers) is named if it exceeds
    ``rtol``. A rigid appendage (no modes) passes.
    """
    if modes.n_modes == 0:
        return
    with np.errstate(all="ignore"):
        Mq = modes.modal_mass()
        if not np.all(np.isfinite(Mq)):
            raise ModelError("modal mass matrix is not finite (mode shapes too large)")
        d = np.diag(Mq).copy()
        if np.any(d <= 0.0):
            k = int(np.argmin(d))
            raise ModelError(
                f"mode {k + 1} has zero modal mass (its shape vanishes at every massed node)"
            )
        err = np.abs(Mq) / np.sqrt(np.outer(d, d))
    np.fill_diagonal(err, np.abs(d - 1.0))
    err = np.triu(err)  # M_q is symmetric: report pairs with i <= j
    i, j = (int(v) for v in np.unravel_index(int(np.argmax(err)), err.shape))
    if err[i, j] > rtol:
        if i == j:
            hint = "give generalised_masses to normalise modes of arbitrary scale"
        else:
            hint = (
                "the modes are not orthogonal with these nodal masses (do they match the "
                "mass matrix the modes were computed with?)"
            )
        raise ModelError(
            f"modes are not mass-orthonormal: worst pair ({i + 1}, {j + 1}) has "
            f"M_q[{i + 1},{j + 1}] = {Mq[i, j]:.6g} (want {1 if i == j else 0}; tolerance "
            f"{rtol:g} relative to the diagonal); {hint}"
        )


def read_inertia(t: Table, key: str, *, default: object = MISSING) -> FloatArray:
    J = t.array(key, (3, 3), default=default)
    try:
        check_inertia(J, t.name(key))
    except ModelError as exc:
        raise exc.located(t.where) from None
    return J


def check_spd(t: Table, A: FloatArray, key: str) -> None:
    """Symmetric (to 1e-9 of its largest entry) and positive definite."""
    scale = float(np.max(np.abs(A)))
    asym = float(np.max(np.abs(A - A.T)))
    if scale == 0.0:
        raise t.error(f"{t.name(key)} must be positive definite, got all zeros")
    if asym > 1e-9 * scale:
        raise t.error(f"{t.name(key)} must be symmetric, got {show(A)}")
    eig = np.linalg.eigvalsh(0.5 * (A + A.T))
    if eig[0] <= 1e-12 * scale:
        raise t.error(f"{t.name(key)} must be positive definite, got eigenvalues {show(eig)}")


def read_modal_data(t: Table, *, zeta: float, base_dir: Path) -> NodalModes | InterfaceModes:
    t.check_keys(_SOURCES)
    source = t.exactly_one(_SOURCES)
    if source == "file":
        rel = t.string("file")
        modes = _read_nodal_file(base_dir / rel, t, zeta=zeta)
    elif source == "interface_file":
        rel = t.string("interface_file")
        path = base_dir / rel
        try:
            data = _read_json(path)
        except DataFileError as exc:
            raise exc.located(t.where) from None
        sub = Table.of(data, where=f"{t.where}: {path}", name="interface file content")
        return _read_interface(sub, zeta=zeta)
    elif source == "interface":
        return _read_interface(t.table("interface"), zeta=zeta)
    elif source == "rigid":
        return _read_rigid(t.table("rigid"))
    else:
        modes = _generate(t.table(source), source, zeta=zeta)
    try:
        check_mass_orthonormal(modes)
    except ModelError as exc:
        raise exc.located(f"{t.where}: {t.name(source)}") from None
    return modes


def _read_nodal_file(path: Path, t: Table, *, zeta: float) -> NodalModes:
    suffix = path.suffix.lower()
    try:
        if suffix == ".npz":
            raw = read_bytes(path)
            if not raw.startswith(b"PK"):
                raise DataFileError("not an NPZ file (no zip signature)", where=str(path))
            return read_nodal_npz(path, default_zeta=zeta)
        if suffix == ".csv":
            return read_nodal_csv(path, default_zeta=zeta)
    except (DataFileError, ModelError) as exc:
        raise exc.located(t.where) from None
    raise t.error(f"{t.name('file')} must end in .npz or .csv, got {str(path)!r}")


def _read_interface(t: Table, *, zeta: float) -> InterfaceModes:
    t.check_keys(
        INTERFACE_KEYS,
        required=("mass_kg", "first_moment_kgm", "inertia_kgm2", "frequencies_hz"),
    )
    if t.data.get("frequencies_hz") == []:
        extra = [k for k in ("modal_mass", "participation_t", "participation_r", "damping")
                 if t.has(k) and t.data[k] not in ([], [[], [], []])]  # fmt: skip
        if extra:
            raise t.error(
                f"{t.name(extra[0])} given but frequencies_hz = [] (a rigid appendage, no modes)"
            )
    else:
        for key in ("participation_t", "participation_r"):
            if not t.has(key):
                raise t.error(f"missing required key {t.name(key)!r}")
    # frequencies_hz = [] is a rigid appendage: no modes, no participation factors needed.
    rigid = t.data.get("frequencies_hz") == []
    freqs = np.zeros(0) if rigid else t.array("frequencies_hz", (None,))
    n = freqs.size
    mass = t.number("mass_kg", positive=True)
    S0 = t.array("first_moment_kgm", (3,))
    I0 = read_inertia(t, "inertia_kgm2")
    try:
        M_q = np.eye(0) if rigid else t.array("modal_mass", (n, n), default=np.eye(n))
        P_t = np.zeros((3, 0)) if rigid else t.array("participation_t", (3, n))
        P_r = np.zeros((3, 0)) if rigid else t.array("participation_r", (3, n))
        damping = t.array("damping", (n,), default=np.full(n, zeta))
    except ModelError as exc:
        if "shape" not in exc.detail:
            raise
        raise t.error(f"{exc.detail} (n = {n} modes, from frequencies_hz)") from None
    if t.has("modal_mass"):
        check_spd(t, M_q, "modal_mass")
    # The inertia about the centre of mass must be valid too (InterfaceModes checks it as
    # well, but would overflow on an absurd S0 / mass): name the file's fields here.
    with np.errstate(all="ignore"):
        c = S0 / mass
        I_c = I0 - mass * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
    if not np.all(np.isfinite(I_c)):
        raise t.error(
            f"{t.name('first_moment_kgm')} / {t.name('mass_kg')} puts the centre of mass at "
            f"{show(c)} m: not finite"
        )
    try:
        check_inertia(I_c, f"{t.name('inertia_kgm2')} referred to the centre of mass")
    except ModelError as exc:
        raise exc.located(t.where) from None
    try:
        return InterfaceModes(
            mass=mass,
            S0=S0,
            I0=I0,
            M_q=M_q,
            P_t=P_t,
            P_r=P_r,
            Omega=2.0 * np.pi * freqs,
            zeta=damping,
        )
    except ModelError as exc:
        raise exc.located(f"{t.where}: {t.prefix.rstrip('.')}" if t.prefix else t.where) from None


def _read_rigid(t: Table) -> InterfaceModes:
    """A rigid appendage: mass, centre of mass from the interface point, inertia about it."""
    t.check_keys(_RIGID_KEYS, required=_RIGID_KEYS)
    mass = t.number("mass_kg", positive=True)
    c = t.array("com_m", (3,))
    I_c = read_inertia(t, "inertia_kgm2")
    with np.errstate(all="ignore"):
        I0 = I_c + mass * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
    if not np.all(np.isfinite(I0)):
        raise t.error(f"{t.name('com_m')} = {show(c)} m gives a non-finite inertia")
    try:
        return InterfaceModes(
            mass=mass,
            S0=mass * c,
            I0=I0,
            M_q=np.eye(0),
            P_t=np.zeros((3, 0)),
            P_r=np.zeros((3, 0)),
            Omega=np.zeros(0),
            zeta=np.zeros(0),
        )
    except ModelError as exc:
        raise exc.located(t.where) from None


def _generate(t: Table, source: str, *, zeta: float) -> NodalModes:
    """Modes from the built-in FE generator (:mod:`acs.model.fe`)."""
    from acs.model import fe

    spec: fe.BeamSpec | fe.PanelSpec
    if source == "beam":
        t.check_keys(
            _BEAM_KEYS,
            required=(
                "length_m",
                "mass_per_length_kg_m",
                "EI_y_Nm2",
                "EI_z_Nm2",
                "GJ_Nm2",
                "EA_N",
            ),
        )
        tip_inertia = t.array("tip_inertia_kgm2", (3, 3), default=np.zeros((3, 3)))
        if t.has("tip_inertia_kgm2") and np.any(tip_inertia != 0.0):
            try:
                check_inertia(tip_inertia, t.name("tip_inertia_kgm2"))
            except ModelError as exc:
                raise exc.located(t.where) from None
        spec = fe.BeamSpec(
            length=t.number("length_m", positive=True),
            n_elements=t.integer("n_elements", default=40, low=1, high=MAX_BEAM_ELEMENTS),
            mass_per_length=t.number("mass_per_length_kg_m", positive=True),
            EI_y=t.number("EI_y_Nm2", positive=True),
            EI_z=t.number("EI_z_Nm2", positive=True),
            GJ=t.number("GJ_Nm2", positive=True),
            EA=t.number("EA_N", positive=True),
            polar_inertia_per_length=t.number(
                "polar_inertia_per_length_kgm", default=0.0, nonnegative=True
            ),
            tip_mass=t.number("tip_mass_kg", default=0.0, nonnegative=True),
            tip_inertia=tip_inertia,
            n_modes=t.optional_integer("n_modes", low=1),
            zeta=zeta,
        )
    else:
        t.check_keys(_PANEL_KEYS, required=("length_m", "width_m", "areal_density_kg_m2", "D_Nm"))
        n_x = t.integer("n_x", default=12, low=1)
        n_y = t.integer("n_y", default=6, low=1)
        if (n_x + 1) * (n_y + 1) > MAX_PANEL_NODES:
            raise t.error(
                f"{t.name('n_x')} x {t.name('n_y')} = {n_x} x {n_y} gives "
                f"{(n_x + 1) * (n_y + 1)} nodes, more than {MAX_PANEL_NODES}"
            )
        nu = t.number("nu", default=0.3)
        if not -1.0 < nu <= 0.5:
            raise t.error(f"{t.name('nu')} must be in (-1, 0.5], got {nu}")
        spec = fe.PanelSpec(
            length=t.number("length_m", positive=True),
            width=t.number("width_m", positive=True),
            root_offset=t.number("root_offset_m", default=0.0, nonnegative=True),
            areal_density=t.number("areal_density_kg_m2", positive=True),
            D=t.number("D_Nm", positive=True),
            nu=nu,
            in_plane_EA_per_width=t.number("in_plane_EA_per_width_N_m", default=1e8, positive=True),
            n_x=n_x,
            n_y=n_y,
            n_modes=t.integer("n_modes", default=20, low=1),
            zeta=zeta,
        )
    try:
        return fe.generate(spec)
    except ModelError as exc:
        raise exc.located(f"{t.where}: {t.prefix.rstrip('.')}") from None


def _read_json(path: Path) -> object:
    text = read_text(path)
    try:
        return json.loads(text)
    except (ValueError, RecursionError) as exc:  # JSONDecodeError is a ValueError
        raise DataFileError(f"not valid JSON ({exc})", where=str(path)) from None
