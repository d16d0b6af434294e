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

import math
import tomllib
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from acs.errors import DataFileError, ModelError
from acs.io.modal_data import (
    check_mass_orthonormal,
    read_inertia,
    read_modal_data,
)
from acs.io.nodal_csv import read_nodal_csv, read_text, write_nodal_csv
from acs.io.toml_schema import Table, show, type_name
from acs.model.spec import (
    DEFAULT_ZETA,
    R_EARTH,
    Appendage,
    AppendageKind,
    Bus,
    Orbit,
    Spacecraft,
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
#: ``orientation_dcm`` is accepted (and re-orthonormalised) if ``|C^T C - I| <= DCM_TOL``.
DCM_TOL = 1e-6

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
        sc = Spacecraft(name=name, bus=bus, appendages=tuple(appendages), orbit=orbit, source=where)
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


def _read_bus(t: Table) -> Bus:
    t.check_keys(_BUS_KEYS, required=("mass_kg", "inertia_kgm2"))
    mass = t.number("mass_kg", positive=True)
    J = read_inertia(t, "inertia_kgm2")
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
    modes = read_modal_data(modal, zeta=zeta, base_dir=base_dir)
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
