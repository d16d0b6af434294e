"""Spacecraft specification: frozen, validated data classes (SI units throughout).

Frames and conventions (spec ``dynamics.md`` §1, §3):

* Bus reference frame ``B``: the frame in which the model file gives all bus-side vectors.
  The bus centre of mass sits at ``Bus.com_offset`` in that frame. Inside the plant every
  vector is re-referred to the bus centre of mass ``O_s``.
* Appendage frame: origin at the interface point (clamp or hinge point), axes fixed in the
  undeformed appendage. ``C_b0`` maps appendage-frame components to bus components at the
  reference hinge angle: ``v_B = C_b0 @ v_A``. For a hinged appendage
  ``C_BP(phi) = R(e, phi) @ C_b0`` with ``R`` the right-handed rotation about ``axis``.
* Mode shapes: the elastic displacement of node ``i`` is ``phi_t[i] @ q`` (appendage frame),
  its small elastic rotation ``phi_r[i] @ q``.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from acs.errors import ModelError

FloatArray = NDArray[np.float64]

#: Default modal damping ratio when a model file states none (0.5 %, a common structures value).
DEFAULT_ZETA = 0.005
#: Earth's gravitational parameter, m^3/s^2 (EGM2008 / WGS 84).
MU_EARTH = 3.986004418e14
#: Earth's equatorial radius, m (WGS 84).
R_EARTH = 6378137.0


def _as_array(value: object, name: str, shape: tuple[int | None, ...]) -> FloatArray:
    """Convert to a float array, check the shape (``None`` = any length) and finiteness."""
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"{name} must be numeric, got {value!r}") from exc
    if arr.ndim != len(shape) or any(
        want is not None and got != want for got, want in zip(arr.shape, shape, strict=True)
    ):
        want_txt = (
            "("
            + ", ".join("n" if s is None else str(s) for s in shape)
            + (",)" if len(shape) == 1 else ")")
        )
        raise ModelError(f"{name} must have shape {want_txt}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise ModelError(f"{name} must be finite, got {float(arr[bad])} at index {bad}")
    arr.setflags(write=False)
    return arr


def check_inertia(J: FloatArray, name: str, *, rtol: float = 1e-9) -> None:
    """Raise :class:`ModelError` unless ``J`` is a physical inertia tensor.

    Symmetric to ``rtol`` of its norm, positive definite, and its principal moments satisfy
    the triangle inequality ``J1 + J2 >= J3`` (to ``rtol``; equality is a flat body).
    """
    scale = float(np.max(np.abs(J)))
    if scale == 0.0:
        raise ModelError(f"{name} must be positive definite, got all zeros")
    asym = float(np.max(np.abs(J - J.T)))
    if asym > rtol * scale:
        raise ModelError(f"{name} must be symmetric, got J - J^T up to {asym:.3g}")
    eig = np.linalg.eigvalsh(0.5 * (J + J.T))
    if eig[0] <= rtol * scale:
        raise ModelError(f"{name} must be positive definite, got principal moments {eig}")
    if eig[0] + eig[1] < eig[2] * (1.0 - 1e-6):
        raise ModelError(
            f"{name} violates the triangle inequality J1 + J2 >= J3: principal moments {eig}"
        )


def rotation_matrix(axis: FloatArray, angle: float) -> FloatArray:
    """Right-handed rotation ``R(e, angle) = I + sin a [e x] + (1 - cos a) [e x]^2``."""
    e = np.asarray(axis, dtype=float)
    ex = skew(e)
    return np.eye(3) + np.sin(angle) * ex + (1.0 - np.cos(angle)) * (ex @ ex)


def skew(v: FloatArray) -> FloatArray:
    """Cross-product matrix: ``skew(a) @ b == np.cross(a, b)``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@dataclass(frozen=True, kw_only=True)
class NodalModes:
    """Cantilever modes of an appendage at its nodes (docs/dynamics.md §2, nodal model).

    Attributes
    ----------
    node_ids : (N,) int
    r : (N, 3) m — undeformed node positions, appendage frame, from the interface point.
    m : (N,) kg — nodal masses (> 0 for at least one node, >= 0 each).
    j : (N, 3, 3) kg m^2 or None — nodal rotary inertia about the node, appendage frame.
    phi_t : (N, 3, n) — translational mode shapes (m per unit modal coordinate).
    phi_r : (N, 3, n) or None — rotational mode shapes (rad per unit modal coordinate).
    Omega : (n,) rad/s — cantilever eigen-frequencies (> 0).
    zeta : (n,) — modal damping ratios (>= 0).
    """

    node_ids: NDArray[np.int64]
    r: FloatArray
    m: FloatArray
    phi_t: FloatArray
    Omega: FloatArray
    zeta: FloatArray
    j: FloatArray | None = None
    phi_r: FloatArray | None = None

    def __post_init__(self) -> None:
        ids = np.asarray(self.node_ids)
        if ids.ndim != 1 or ids.size == 0 or not np.issubdtype(ids.dtype, np.integer):
            raise ModelError(f"node_ids must be a non-empty 1-D integer array, got {ids!r}")
        n_nodes = ids.size
        if np.unique(ids).size != n_nodes:
            raise ModelError("node_ids must be unique")
        object.__setattr__(self, "node_ids", ids.astype(np.int64))
        object.__setattr__(self, "r", _as_array(self.r, "positions", (n_nodes, 3)))
        object.__setattr__(self, "m", _as_array(self.m, "masses", (n_nodes,)))
        phi_t = _as_array(self.phi_t, "mode_shapes", (n_nodes, 3, None))
        n = phi_t.shape[2]
        object.__setattr__(self, "phi_t", phi_t)
        object.__setattr__(self, "Omega", _as_array(self.Omega, "frequencies", (n,)))
        object.__setattr__(self, "zeta", _as_array(self.zeta, "damping", (n,)))
        if self.j is not None:
            object.__setattr__(self, "j", _as_array(self.j, "rotary_inertia", (n_nodes, 3, 3)))
        if self.phi_r is not None:
            object.__setattr__(
                self, "phi_r", _as_array(self.phi_r, "mode_rotations", (n_nodes, 3, n))
            )
        if np.any(self.m < 0.0) or not np.any(self.m > 0.0):
            i = int(np.argmin(self.m))
            raise ModelError(
                f"masses must be >= 0 with at least one > 0, got {self.m[i]} at node {int(ids[i])}"
            )
        _check_freq_damping(self.Omega, self.zeta)

    @property
    def n_modes(self) -> int:
        return int(self.phi_t.shape[2])

    def modal_mass(self) -> FloatArray:
        """``M_q = sum_i m_i A_i^T A_i (+ rotary inertia terms)``, shape (n, n)."""
        A = self.phi_t
        Mq = np.einsum("i,iak,ial->kl", self.m, A, A, optimize=True)
        if self.j is not None and self.phi_r is not None:
            Mq = Mq + np.einsum("iak,iab,ibl->kl", self.phi_r, self.j, self.phi_r, optimize=True)
        return Mq

    def select(self, keep: NDArray[np.int64]) -> NodalModes:
        """The same nodes with only the modes ``keep`` (indices into the mode list)."""
        keep = np.asarray(keep, dtype=np.int64)
        return NodalModes(
            node_ids=self.node_ids,
            r=self.r,
            m=self.m,
            j=self.j,
            phi_t=self.phi_t[:, :, keep],
            phi_r=None if self.phi_r is None else self.phi_r[:, :, keep],
            Omega=self.Omega[keep],
            zeta=self.zeta[keep],
        )


@dataclass(frozen=True, kw_only=True)
class InterfaceModes:
    """Interface (effective-mass) description of an appendage (docs/dynamics.md §2).

    Enough for the linear model; the nonlinear model built from it drops the dependence
    of the appendage inertia on the modal coordinates (second-order invariants absent).

    Attributes
    ----------
    mass : kg
    S0 : (3,) kg m — first moment ``m c`` about the interface point, appendage frame.
    I0 : (3, 3) kg m^2 — inertia about the interface point, appendage frame.
    M_q : (n, n) — modal mass matrix (identity for mass-normalised modes).
    P_t : (3, n) — translational participation ``sum m_i A_i``.
    P_r : (3, n) — rotational participation about the interface ``sum m_i r_i x A_i``.
    Omega : (n,) rad/s ; zeta : (n,)
    """

    mass: float
    S0: FloatArray
    I0: FloatArray
    M_q: FloatArray
    P_t: FloatArray
    P_r: FloatArray
    Omega: FloatArray
    zeta: FloatArray

    def __post_init__(self) -> None:
        mass = float(self.mass)
        if not np.isfinite(mass) or mass <= 0.0:
            raise ModelError(f"mass must be > 0, got {self.mass}")
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "S0", _as_array(self.S0, "first_moment", (3,)))
        I0 = _as_array(self.I0, "inertia", (3, 3))
        object.__setattr__(self, "I0", I0)
        n = np.asarray(self.Omega).reshape(-1).size
        object.__setattr__(self, "Omega", _as_array(self.Omega, "frequencies", (n,)))
        object.__setattr__(self, "zeta", _as_array(self.zeta, "damping", (n,)))
        object.__setattr__(self, "M_q", _as_array(self.M_q, "modal_mass", (n, n)))
        object.__setattr__(self, "P_t", _as_array(self.P_t, "participation_t", (3, n)))
        object.__setattr__(self, "P_r", _as_array(self.P_r, "participation_r", (3, n)))
        _check_freq_damping(self.Omega, self.zeta)
        # The inertia about the interface must dominate the point-mass inertia of the CoM.
        c = self.S0 / mass
        check_inertia(I0 - mass * (np.dot(c, c) * np.eye(3) - np.outer(c, c)), "inertia about CoM")
        check_free_body_mass(self)

    @property
    def n_modes(self) -> int:
        return int(self.Omega.size)


def check_free_body_mass(data: InterfaceModes, *, rtol: float = 1e-6) -> None:
    """Raise :class:`ModelError` unless the appendage's own mass matrix is positive semi-definite.

    In the coordinates (interface velocity, rotation rate, modal rates) the kinetic energy of
    the free appendage is ``1/2 x^T M x`` with ``M = [[m I, -[S0 x], P_t], [[S0 x], I0, P_r],
    [P_t^T, P_r^T, M_q]]``, a Gram matrix ``sum m_i B_i^T B_i``: participation factors that
    make it indefinite (more effective mass than mass) describe no structure, and the coupled
    mass matrix of the spacecraft would not be positive definite. Checked on the matrix
    scaled to a unit diagonal, to ``rtol`` (interface data printed to 7 digits: 1e-6).
    """
    n = data.n_modes
    M = np.zeros((6 + n, 6 + n))
    M[:3, :3] = data.mass * np.eye(3)
    M[:3, 3:6] = -skew(data.S0)
    M[3:6, :3] = skew(data.S0)
    M[3:6, 3:6] = data.I0
    M[:3, 6:], M[3:6, 6:] = data.P_t, data.P_r
    M[6:, :3], M[6:, 3:6] = data.P_t.T, data.P_r.T
    M[6:, 6:] = data.M_q
    d = np.sqrt(np.abs(np.diag(M)))
    if np.any(d == 0.0):
        return  # a zero diagonal is reported by the modal-mass and inertia checks
    with np.errstate(all="ignore"):
        Ms = M / np.outer(d, d)
        lam = np.linalg.eigvalsh(0.5 * (Ms + Ms.T)) if np.all(np.isfinite(Ms)) else None
    if lam is None or lam[0] < -rtol:
        got = "not finite" if lam is None else f"smallest scaled eigenvalue {lam[0]:.3g}"
        raise ModelError(
            "the participation factors do not fit the mass and inertia: the appendage mass "
            "matrix [[m, S0, P_t], [S0, I0, P_r], [P_t^T, P_r^T, M_q]] is not positive "
            f"semi-definite ({got}; the modal effective masses exceed the appendage's)"
        )


def _check_freq_damping(Omega: FloatArray, zeta: FloatArray) -> None:
    if np.any(Omega <= 0.0):
        k = int(np.argmin(Omega))
        raise ModelError(f"mode {k + 1}: frequency must be > 0, got {Omega[k] / (2 * np.pi)} Hz")
    if np.any(zeta < 0.0) or np.any(zeta >= 1.0):
        k = int(np.argmax((zeta < 0.0) | (zeta >= 1.0)))
        raise ModelError(f"mode {k + 1}: damping ratio must be in [0, 1), got {zeta[k]}")


class AppendageKind(enum.Enum):
    CLAMPED = "clamped"
    HINGED = "hinged"


@dataclass(frozen=True, kw_only=True)
class Appendage:
    """One flexible appendage, clamped or on a one-axis hinge (docs/dynamics.md §1).

    Attributes
    ----------
    name : str
    kind : AppendageKind
    point : (3,) m — interface (clamp or hinge) point in the bus reference frame.
    C_b0 : (3, 3) — appendage-to-bus rotation at ``phi = 0`` (orthonormal, det +1).
    modes : NodalModes or InterfaceModes
    axis : (3,) — unit hinge axis ``e`` in bus axes (hinged only).
    k_spring : N m/rad — hinge spring about ``phi_ref`` (hinged only; 0 = free hinge).
    c_damper : N m s/rad — hinge viscous damper (hinged only).
    phi_ref : rad — spring neutral angle.
    phi_limits : (2,) rad or None — mechanical stops (reported by simulations).
    pointing_nodes : mapping output name -> node id, for pointing outputs (needs rotations).
    """

    name: str
    kind: AppendageKind
    point: FloatArray
    C_b0: FloatArray
    modes: NodalModes | InterfaceModes
    axis: FloatArray | None = None
    k_spring: float = 0.0
    c_damper: float = 0.0
    phi_ref: float = 0.0
    phi_limits: FloatArray | None = None
    pointing_nodes: dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.name or not self.name.replace("_", "").isalnum():
            raise ModelError(f"name must be a non-empty identifier, got {self.name!r}")
        object.__setattr__(self, "point", _as_array(self.point, "point", (3,)))
        C = _as_array(self.C_b0, "orientation", (3, 3))
        err = float(np.max(np.abs(C.T @ C - np.eye(3))))
        if err > 1e-9 or np.linalg.det(C) < 0.0:
            raise ModelError(
                f"orientation must be a proper rotation matrix, got C^T C - I up to {err:.3g}, "
                f"det {np.linalg.det(C):.6g}"
            )
        object.__setattr__(self, "C_b0", C)
        if self.kind is AppendageKind.HINGED:
            if self.axis is None:
                raise ModelError("a hinged appendage needs a hinge axis")
            e = _as_array(self.axis, "axis", (3,))
            norm = float(np.linalg.norm(e))
            if norm < 1e-12:
                raise ModelError(f"axis must be a non-zero vector, got {e.tolist()}")
            object.__setattr__(self, "axis", _as_array(e / norm, "axis", (3,)))
            for name in ("k_spring", "c_damper"):
                val = float(getattr(self, name))
                if not np.isfinite(val) or val < 0.0:
                    raise ModelError(f"{name} must be >= 0, got {val}")
                object.__setattr__(self, name, val)
            if not np.isfinite(float(self.phi_ref)):
                raise ModelError(f"phi_ref must be finite, got {self.phi_ref}")
            if self.phi_limits is not None:
                lim = _as_array(self.phi_limits, "angle_limits", (2,))
                if lim[0] >= lim[1]:
                    raise ModelError(f"angle_limits must be increasing, got {lim.tolist()}")
                object.__setattr__(self, "phi_limits", lim)
            _check_hinge_inertia(self)
        elif self.axis is not None or self.k_spring or self.c_damper:
            raise ModelError("a clamped appendage has no hinge axis, spring or damper")
        for out, node in self.pointing_nodes.items():
            if not isinstance(self.modes, NodalModes):
                raise ModelError(f"pointing output {out!r} needs nodal modal data")
            if self.modes.phi_r is None:
                raise ModelError(
                    f"pointing output {out!r} needs rotational mode shapes at the nodes"
                )
            if int(node) not in set(self.modes.node_ids.tolist()):
                raise ModelError(f"pointing output {out!r}: node {node} is not in the modal data")

    @property
    def hinged(self) -> bool:
        return self.kind is AppendageKind.HINGED

    def dcm(self, phi: float | None = None) -> FloatArray:
        """Appendage-to-bus rotation at hinge angle ``phi`` (default ``phi_ref``):
        ``R(e, phi) C_b0`` for a hinged appendage, ``C_b0`` for a clamped one."""
        if not self.hinged:
            return self.C_b0
        return rotation_matrix(self.axis, self.phi_ref if phi is None else phi) @ self.C_b0

    @property
    def n_modes(self) -> int:
        return self.modes.n_modes


def _check_hinge_inertia(app: Appendage) -> None:
    """The hinge angle and the modes must carry inertia of their own.

    With the bus held, the appendage moves in (hinge rate, modal rates) with the mass matrix
    ``[[e^T I0 e, e^T P_r], [P_r^T e, M_q]]`` (appendage axes, about the hinge point). It
    must be positive definite, or the coupled mass matrix of the spacecraft is singular
    (e.g. point masses on the hinge axis and no rotary inertia).
    """
    data = app.modes
    if isinstance(data, NodalModes):
        r, m = data.r, data.m
        I0 = np.einsum("i,ij->", m, r * r) * np.eye(3) - np.einsum("i,ia,ib->ab", m, r, r)
        if data.j is not None:
            I0 = I0 + data.j.sum(axis=0)
        A = data.phi_t
        P_r = np.einsum("i,iak->ak", m, np.cross(r[:, :, None], A, axis=1))
        if data.j is not None and data.phi_r is not None:
            P_r = P_r + np.einsum("iab,ibk->ak", data.j, data.phi_r)
        M_q = data.modal_mass()
    else:
        I0, P_r, M_q = data.I0, data.P_r, data.M_q
    e = app.C_b0.T @ app.axis
    n = M_q.shape[0]
    M = np.empty((1 + n, 1 + n))
    M[0, 0] = e @ I0 @ e
    M[0, 1:] = M[1:, 0] = e @ P_r
    M[1:, 1:] = M_q
    with np.errstate(all="ignore"):
        d = np.sqrt(np.abs(np.diag(M)))
        ok = np.all(np.isfinite(M)) and d[0] > 0.0 and np.all(d > 0.0)
        if ok:
            ok = np.linalg.eigvalsh(M / np.outer(d, d))[0] > 1e-9
    if not ok and not M[0, 0] > 0.0:
        raise ModelError(
            f"no inertia about the hinge axis {app.axis.tolist()}: e^T I e = {M[0, 0]:.6g} "
            "kg m^2 about the hinge point; masses on the hinge axis need rotary inertia"
        )
    if not ok:
        raise ModelError(
            f"the hinge mass matrix [[e^T I e, e^T P_r], [P_r^T e, M_q]] is singular: a "
            f"combination of the modes is a rigid rotation about the hinge axis "
            f"{app.axis.tolist()} (cantilever modes must not move the clamped interface)"
        )


@dataclass(frozen=True, kw_only=True)
class Bus:
    """Rigid bus: mass (kg), inertia about its own centre of mass (kg m^2, bus axes),
    centre-of-mass position in the bus reference frame (m)."""

    mass: float
    J: FloatArray
    com_offset: FloatArray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        mass = float(self.mass)
        if not np.isfinite(mass) or mass <= 0.0:
            raise ModelError(f"mass must be > 0, got {self.mass}")
        object.__setattr__(self, "mass", mass)
        J = _as_array(self.J, "inertia", (3, 3))
        check_inertia(J, "inertia")
        object.__setattr__(self, "J", J)
        object.__setattr__(self, "com_offset", _as_array(self.com_offset, "com_offset", (3,)))


@dataclass(frozen=True, kw_only=True)
class Orbit:
    """Keplerian orbit of the system centre of mass (angles in rad, lengths in m)."""

    semi_major_axis: float
    eccentricity: float = 0.0
    inclination: float = 0.0
    raan: float = 0.0
    arg_perigee: float = 0.0
    true_anomaly: float = 0.0
    mu: float = MU_EARTH

    def __post_init__(self) -> None:
        if not np.isfinite(self.semi_major_axis) or self.semi_major_axis <= R_EARTH:
            raise ModelError(
                f"semi-major axis must exceed the Earth radius, got {self.semi_major_axis} m"
            )
        if not 0.0 <= self.eccentricity < 1.0:
            raise ModelError(f"eccentricity must be in [0, 1), got {self.eccentricity}")
        if self.semi_major_axis * (1.0 - self.eccentricity) <= R_EARTH:
            raise ModelError("perigee is below the Earth's surface")

    @property
    def mean_motion(self) -> float:
        """rad/s"""
        return float(np.sqrt(self.mu / self.semi_major_axis**3))

    def state(self) -> tuple[FloatArray, FloatArray]:
        """Inertial position and velocity (m, m/s) at the epoch."""
        a, e, nu = self.semi_major_axis, self.eccentricity, self.true_anomaly
        p = a * (1.0 - e * e)
        r = p / (1.0 + e * np.cos(nu))
        r_pf = r * np.array([np.cos(nu), np.sin(nu), 0.0])
        v_pf = np.sqrt(self.mu / p) * np.array([-np.sin(nu), e + np.cos(nu), 0.0])
        Q = (
            rotation_matrix(np.array([0.0, 0.0, 1.0]), self.raan)
            @ rotation_matrix(np.array([1.0, 0.0, 0.0]), self.inclination)
            @ rotation_matrix(np.array([0.0, 0.0, 1.0]), self.arg_perigee)
        )
        return Q @ r_pf, Q @ v_pf


@dataclass(frozen=True, kw_only=True)
class Spacecraft:
    """Bus + appendages + orbit. Appendage names are unique. ``source``: the model file it
    was read from (named in messages about the assembled model), or ``""``."""

    name: str
    bus: Bus
    appendages: tuple[Appendage, ...]
    orbit: Orbit | None = None
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        names = [a.name for a in self.appendages]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ModelError(f"appendage names must be unique, got {sorted(dup)} twice")
        object.__setattr__(self, "appendages", tuple(self.appendages))

    @property
    def hinged(self) -> tuple[Appendage, ...]:
        return tuple(a for a in self.appendages if a.hinged)

    def appendage(self, name: str) -> Appendage:
        for a in self.appendages:
            if a.name == name:
                return a
        raise ModelError(f"no appendage named {name!r}; have {[a.name for a in self.appendages]}")
