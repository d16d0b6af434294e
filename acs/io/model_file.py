"""Spacecraft model files (TOML, ``schema_version = 1``) -> :class:`acs.model.spec.Spacecraft`.

The format is documented in ``docs/model-format.md``: SI units inside, units as field-name
suffixes (``mass_kg``, ``phi_ref_deg``), converted here at the I/O edge. Every error is an
:class:`acs.errors.ModelError` or :class:`acs.errors.DataFileError` whose message names the
file, the field (with the appendage name) and echoes the value, e.g.
``models/sat.toml: appendage 'panel': unknown key 'sping_Nm_per_rad' (did you mean
'spring_Nm_per_rad'?)``.

Public API
----------
* :func:`load_model` — read a model file.
* :func:`parse_model` — the same from an already parsed TOML document.
* :func:`dcm_from_zyx_deg` — the ``orientation_zyx_deg`` convention.
* :func:`read_nodal_csv`, :func:`write_nodal_csv` — the CSV nodal-modes layout (from
  :mod:`acs.io.nodal_csv`, re-exported here).
* :func:`check_mass_orthonormal` — the modal-mass check applied to all nodal data.
"""

from __future__ import annotations

import json
import math
import tomllib
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from acs.errors import DataFileError, ModelError
from acs.io.nodal import read_nodal_npz
from acs.io.nodal_csv import read_bytes, read_nodal_csv, read_text, write_nodal_csv
from acs.io.toml_schema import MISSING, Table, show, type_name
from acs.model.spec import (
    DEFAULT_ZETA,
    R_EARTH,
    Appendage,
    AppendageKind,
    Bus,
    InterfaceModes,
    NodalModes,
    Orbit,
    Spacecraft,
    check_inertia,
    rotation_matrix,
)

__all__ = [
    "SCHEMA_VERSION",
    "check_mass_orthonormal",
    "dcm_from_zyx_deg",
    "load_model",
    "parse_model",
    "read_nodal_csv",
    "write_nodal_csv",
]

FloatArray = NDArray[np.float64]

#: The model-file schema this version of acs reads.
SCHEMA_VERSION = 1
#: Tolerance of the mass-orthonormality check, relative to the modal-mass diagonal.
ORTHONORMAL_RTOL = 1e-6
#: ``orientation_dcm`` is accepted (and re-orthonormalised) if ``|C^T C - I| <= DCM_TOL``.
DCM_TOL = 1e-6
#: Sanity limits of the built-in FE generator (dense matrices: keeps a solve to seconds).
MAX_BEAM_ELEMENTS = 500
MAX_PANEL_NODES = 600

_TOP_KEYS = ("schema_version", "name", "description", "bus", "orbit", "appendage")
_BUS_KEYS = ("mass_kg", "inertia_kgm2", "com_offset_m")
_ORBIT_KEYS = (
    "altitude_km",
    "semi_major_axis_km",
    "eccentricity",
    "inclination_deg",
    "raan_deg",
    "arg_perigee_deg",
    "true_anomaly_deg",
)
_APPENDAGE_KEYS = (
    "name",
    "kind",
    "point_m",
    "orientation_dcm",
    "orientation_zyx_deg",
    "damping",
    "pointing_nodes",
    "modal_data",
)
_HINGE_KEYS = (
    "axis",
    "spring_Nm_per_rad",
    "damper_Nms_per_rad",
    "phi_ref_deg",
    "angle_limits_deg",
)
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


# ----------------------------------------------------------------------------- entry points


def load_model(path: Path) -> Spacecraft:
    """Read a spacecraft model file.

    Parameters
    ----------
    path
        The ``.toml`` model file; data files it names are resolved relative to its folder.

    Returns
    -------
    Spacecraft
        Validated bus, appendages (in file order) and optional orbit, SI units.

    Raises
    ------
    DataFileError
        The model file or a data file is missing, unreadable or not valid TOML/NPZ/CSV/JSON.
    ModelError
        Any invalid content: unknown keys, wrong types, non-physical values.
    """
    path = Path(path)
    text = read_text(path)
    try:
        doc = tomllib.loads(text)
    except (ValueError, RecursionError) as exc:  # TOMLDecodeError is a ValueError
        raise DataFileError(f"not valid TOML ({exc})", where=str(path)) from None
    return parse_model(doc, where=str(path), base_dir=path.parent)


def parse_model(doc: Mapping[str, object], *, where: str, base_dir: Path) -> Spacecraft:
    """Build a :class:`Spacecraft` from a parsed model document.

    ``where`` prefixes every error message (normally the file name); relative data-file
    paths are resolved against ``base_dir``.
    """
    top = Table.of(doc, where=where, name="model")
    _check_schema_version(top)
    top.check_keys(_TOP_KEYS, required=("name", "bus"))
    name = top.string("name")
    if not name.strip():
        raise top.error(f"name must be a non-empty string, got {name!r}")
    top.optional_string("description")
    bus = _read_bus(_section(top, "bus"))
    orbit = None
    if top.has("orbit"):
        orbit = _read_orbit(_section(top, "orbit"))
    appendages = []
    for k, entry in enumerate(top.table_list("appendage")):
        appendages.append(_read_appendage(entry, k, where=where, base_dir=Path(base_dir)))
    try:
        sc = Spacecraft(
            name=name, bus=bus, appendages=tuple(appendages), orbit=orbit, source=where
        )
    except ModelError as exc:
        raise exc.located(where) from None
    from acs.io.plausibility import model_warnings, warn

    warn([f"{where}: {m}" for m in model_warnings(sc)])
    return sc


def dcm_from_zyx_deg(yaw_deg: float, pitch_deg: float, roll_deg: float) -> FloatArray:
    """Appendage-to-bus rotation ``C_b0`` from 3-2-1 (z-y-x) Euler angles in degrees.

    ``C_b0 = R_z(yaw) R_y(pitch) R_x(roll)`` with ``R_a(angle)`` the right-handed rotation
    about axis ``a``. Starting with the appendage axes along the bus axes, the appendage is
    turned by ``yaw`` about z, then by ``pitch`` about its (once-turned) y axis, then by
    ``roll`` about its (twice-turned) x axis. Equivalently ``C_b0^T`` is the aerospace
    3-2-1 direction-cosine matrix ``R1(roll) R2(pitch) R3(yaw)`` from bus to appendage axes.
    Example: ``yaw = 90`` puts the appendage +x axis along the bus +y axis.
    """
    z, y, x = np.eye(3)[2], np.eye(3)[1], np.eye(3)[0]
    return (
        rotation_matrix(z, math.radians(yaw_deg))
        @ rotation_matrix(y, math.radians(pitch_deg))
        @ rotation_matrix(x, math.radians(roll_deg))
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


# ----------------------------------------------------------------------------- sections


def _check_schema_version(top: Table) -> None:
    if not top.has("schema_version"):
        raise top.error(f"missing required key 'schema_version' (this acs reads {SCHEMA_VERSION})")
    version = top.data["schema_version"]
    if isinstance(version, bool) or not isinstance(version, int):
        raise top.error(
            f"schema_version must be an integer, got {type_name(version)} {show(version)}"
        )
    if version != SCHEMA_VERSION:
        raise top.error(f"unsupported schema_version {version} (this acs reads {SCHEMA_VERSION})")


def _section(top: Table, key: str) -> Table:
    """A top-level section as its own location (``file: bus``)."""
    return Table.of(top.data[key], where=f"{top.where}: {key}", name=key)


def _inertia(t: Table, key: str, *, default: object = MISSING) -> FloatArray:
    J = t.array(key, (3, 3), default=default)
    try:
        check_inertia(J, t.name(key))
    except ModelError as exc:
        raise exc.located(t.where) from None
    return J


def _check_spd(t: Table, A: FloatArray, key: str) -> None:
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


def _read_bus(t: Table) -> Bus:
    t.check_keys(_BUS_KEYS, required=("mass_kg", "inertia_kgm2"))
    mass = t.number("mass_kg", positive=True)
    J = _inertia(t, "inertia_kgm2")
    com = t.array("com_offset_m", (3,), default=np.zeros(3))
    try:
        return Bus(mass=mass, J=J, com_offset=com)
    except ModelError as exc:
        raise exc.located(t.where) from None


def _read_orbit(t: Table) -> Orbit:
    t.check_keys(_ORBIT_KEYS)
    size = t.exactly_one(("altitude_km", "semi_major_axis_km"))
    if size == "altitude_km":
        a = R_EARTH + 1e3 * t.number("altitude_km", positive=True)
    else:
        a = 1e3 * t.number("semi_major_axis_km", positive=True)
        if a <= R_EARTH:
            raise t.error(
                f"semi_major_axis_km must exceed the Earth radius {R_EARTH / 1e3} km, got {a / 1e3}"
            )
    ecc = t.number("eccentricity", default=0.0, nonnegative=True, below=1.0)
    inc = t.number("inclination_deg", default=0.0)
    if not 0.0 <= inc <= 180.0:
        raise t.error(f"inclination_deg must be in [0, 180], got {inc}")
    angles = {
        k: math.radians(t.number(f"{k}_deg", default=0.0))
        for k in ("raan", "arg_perigee", "true_anomaly")
    }
    try:
        return Orbit(semi_major_axis=a, eccentricity=ecc, inclination=math.radians(inc), **angles)
    except ModelError as exc:
        raise exc.located(t.where) from None


def _read_appendage(entry: object, index: int, *, where: str, base_dir: Path) -> Appendage:
    label = f"appendage #{index + 1}"
    t = Table.of(entry, where=where, name=label)
    t = Table(t.data, f"{where}: {label}")
    name = t.string("name")
    if not name or not name.replace("_", "").isalnum():
        raise t.error(f"name must be an identifier (letters, digits, _), got {name!r}")
    t = Table(t.data, f"{where}: appendage {name!r}")
    t.check_keys(_APPENDAGE_KEYS + _HINGE_KEYS, required=("kind", "modal_data"))
    kind = AppendageKind(t.string("kind", choices=[k.value for k in AppendageKind]))
    if kind is AppendageKind.CLAMPED:
        extra = [k for k in _HINGE_KEYS if t.has(k)]
        if extra:
            raise t.error(f"{extra[0]!r} is only allowed for kind = 'hinged', got kind = 'clamped'")
    elif not t.has("axis"):
        raise t.error("missing required key 'axis' (a hinged appendage needs a hinge axis)")

    point = t.array("point_m", (3,), default=np.zeros(3))
    C_b0 = _orientation(t)
    zeta = t.number("damping", default=DEFAULT_ZETA, nonnegative=True, below=1.0)
    pointing = _pointing_nodes(t)

    hinge: dict[str, object] = {}
    if kind is AppendageKind.HINGED:
        axis = t.array("axis", (3,))
        if float(np.linalg.norm(axis)) < 1e-12:
            raise t.error(f"axis must be a non-zero vector, got {axis.tolist()}")
        limits = None
        if t.has("angle_limits_deg"):
            lim = t.array("angle_limits_deg", (2,))
            if lim[0] >= lim[1]:
                raise t.error(f"angle_limits_deg must be increasing, got {lim.tolist()}")
            limits = np.radians(lim)
        hinge = {
            "axis": axis / np.linalg.norm(axis),
            "k_spring": t.number("spring_Nm_per_rad", default=0.0, nonnegative=True),
            "c_damper": t.number("damper_Nms_per_rad", default=0.0, nonnegative=True),
            "phi_ref": math.radians(t.number("phi_ref_deg", default=0.0)),
            "phi_limits": limits,
        }
    modal = t.table("modal_data")  # last: the cheap checks above fail first
    modes = _read_modal_data(modal, zeta=zeta, base_dir=base_dir)
    try:
        return Appendage(
            name=name,
            kind=kind,
            point=point,
            C_b0=C_b0,
            modes=modes,
            pointing_nodes=pointing,
            **hinge,  # type: ignore[arg-type]
        )
    except ModelError as exc:
        raise exc.located(t.where) from None


def _orientation(t: Table) -> FloatArray:
    key = t.at_most_one(("orientation_dcm", "orientation_zyx_deg"))
    if key is None:
        return np.eye(3)
    if key == "orientation_zyx_deg":
        yaw, pitch, roll = t.array(key, (3,))
        return dcm_from_zyx_deg(yaw, pitch, roll)
    C = t.array(key, (3, 3))
    err = float(np.max(np.abs(C.T @ C - np.eye(3))))
    det = float(np.linalg.det(C))
    if err > DCM_TOL or det <= 0.0:
        raise t.error(
            f"orientation_dcm must be a proper rotation matrix (C^T C = I to {DCM_TOL:g}, "
            f"det +1), got |C^T C - I| up to {err:.3g}, det {det:.6g}: {show(C)}"
        )
    U, _, Vt = np.linalg.svd(C)  # nearest rotation (polar factor)
    return U @ Vt


def _pointing_nodes(t: Table) -> dict[str, int]:
    if not t.has("pointing_nodes"):
        return {}
    table = t.table("pointing_nodes")
    out: dict[str, int] = {}
    for key in table.data:
        if not key or not key.replace("_", "").isalnum():
            raise t.error(f"pointing_nodes: output name must be an identifier, got {key!r}")
        out[key] = table.integer(key, low=-(2**63), high=2**63 - 1)
    return out


# ----------------------------------------------------------------------------- modal data


def _read_modal_data(t: Table, *, zeta: float, base_dir: Path) -> NodalModes | InterfaceModes:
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
    I0 = _inertia(t, "inertia_kgm2")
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
        _check_spd(t, M_q, "modal_mass")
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
    I_c = _inertia(t, "inertia_kgm2")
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


# ----------------------------------------------------------------------------- JSON


def _read_json(path: Path) -> object:
    text = read_text(path)
    try:
        return json.loads(text)
    except (ValueError, RecursionError) as exc:  # JSONDecodeError is a ValueError
        raise DataFileError(f"not valid JSON ({exc})", where=str(path)) from None
