"""Linearisation at an operating point -> python-control ``StateSpace`` with named signals.

Two operating points (docs/dynamics.md §5): inertial hold (bus at rest in inertial space, any hinge
angles; gravity gradient is not included because it is not constant there) and LVLH/nadir
pointing on a circular orbit (bus axes aligned with the local orbital frame: ``z`` to nadir,
``y`` against the orbit normal, ``x`` completing the triad; reference rate ``(0, -n, 0)``),
with gravity gradient and gyroscopic terms. The operating point is *trimmed*: the static
modal deflection under centrifugal and gravity-gradient loads and the constant bus and hinge
torques that hold it are solved for and reported.

Two independent routes give the same matrices (docs/dynamics.md §7.3): the Jacobian of the nonlinear
casadi model by automatic differentiation (:func:`jacobian_second_order`), and the analytic
form (:mod:`acs.model.linear_analytic`).

State order (docs/dynamics.md §5): ``theta (3), omega (3), then (phi, phi_dot) per hinge, then
(q, q_dot) per appendage``. Signal names (python-control allows no dots): ``theta_x``,
``omega_x``, ``<hinge>_phi``, ``<hinge>_phi_dot``, ``<app>_q1``, ``<app>_q1_dot``; inputs
``T_x, T_y, T_z, <hinge>_M_e, Td_x, Td_y, Td_z``; pointing outputs ``<app>_<name>_x``.
``theta`` is the small rotation of the bus from the reference frame, ``omega`` the bus rate
relative to it, both in bus axes.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from acs.errors import AcsNumericalError, ModelError
from acs.memo import Memo
from acs.model.attitude import from_dcm
from acs.model.linear_analytic import SecondOrder, second_order_model
from acs.model.nonlinear import Formulation, Layout, NonlinearPlant
from acs.model.options import Method, Reference
from acs.model.roles import Role, StateRoles, state_roles
from acs.model.spec import FloatArray, Spacecraft, skew
from acs.model.statespace import NamedStateSpace

if TYPE_CHECKING:
    import control as ct


@dataclass(frozen=True, kw_only=True)
class OperatingPoint:
    """Where to linearise. ``hinge_angles`` in rad by hinge name (default: ``phi_ref``)."""

    reference: Reference = Reference.INERTIAL
    hinge_angles: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True, kw_only=True)
class Trim:
    """Trimmed operating point: shape coordinates ``s0`` and holding inputs ``w0``."""

    s0: FloatArray
    w0: FloatArray  # (T_bus (3), M_e (nh), T_dist (3)) -- T_dist = 0
    rate: FloatArray  # reference angular velocity, bus axes (rad/s)
    R_hat: FloatArray | None  # unit orbit radius, bus axes
    n2: float  # mu / R^3


def _lvlh(plant: NonlinearPlant) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """LVLH frame at the orbit epoch: C_IL, reference rate in L, mu/R^3, R_hat in L."""
    orbit = plant.sc.orbit
    if orbit is None:
        raise ModelError("the LVLH operating point needs an [orbit] in the model")
    if orbit.eccentricity > 1e-3:
        raise ModelError(
            f"the LVLH operating point needs a near-circular orbit, got eccentricity "
            f"{orbit.eccentricity} (> 1e-3)"
        )
    R, V = orbit.state()
    h = np.cross(R, V)
    z = -R / np.linalg.norm(R)
    y = -h / np.linalg.norm(h)
    x = np.cross(y, z)
    C_IL = np.column_stack([x, y, z])
    n = np.linalg.norm(h) / (R @ R)
    return (
        C_IL,
        np.array([0.0, -n, 0.0]),
        orbit.mu / np.linalg.norm(R) ** 3,
        np.array([0.0, 0.0, -1.0]),
    )


def _qmul(a: ca.SX, b: ca.SX) -> ca.SX:
    aw, av, bw, bv = a[0], a[1:4], b[0], b[1:4]
    return ca.vertcat(aw * bw - ca.dot(av, bv), aw * bv + bw * av + ca.cross(av, bv))


class _Chart:
    """Coordinates ``xi = (theta, s, omega_r, s_dot)`` around the reference motion."""

    def __init__(self, plant: NonlinearPlant, op: OperatingPoint) -> None:
        if op.reference is Reference.INERTIAL:
            plant = plant.without_gravity_gradient()
        L = plant.layout
        self.plant = plant
        ns = L.ns
        if op.reference is Reference.LVLH:
            C_IL, w_L, n2, R_hat = _lvlh(plant)
        else:
            C_IL, w_L, n2, R_hat = np.eye(3), np.zeros(3), 0.0, None
        self.w_L, self.n2, self.R_hat = w_L, n2, R_hat
        q_IL = from_dcm(C_IL)
        xi = ca.SX.sym("xi", 2 * (3 + ns))
        w = ca.SX.sym("w", L.nw)
        th, s, wr, sd = xi[0:3], xi[3 : 3 + ns], xi[3 + ns : 6 + ns], xi[6 + ns :]
        vec = th / 2
        q_LB = ca.vertcat(ca.sqrt(1 - ca.dot(vec, vec)), vec)
        q_IB = _qmul(ca.DM(q_IL), q_LB)
        from acs.model.nonlinear import quat_to_dcm

        C_LB = quat_to_dcm(q_LB)
        wL_b = C_LB.T @ ca.DM(w_L)
        omega = wr + wL_b
        x = ca.SX.zeros(L.nx, 1)
        x[L.quat] = q_IB
        x[L.s] = s
        x[L.u] = ca.vertcat(omega, sd)
        if plant.sc.orbit is not None:
            R, V = plant.sc.orbit.state()
            x[L.orbit] = np.concatenate([R, V])
        M, rhs = plant.f_mass_rhs(x, w)
        # Second-order residual form: M u_dot - rhs = 0 with u_dot expressed in xi_ddot:
        # omega_dot = omega_r_dot - omega_r x wL_b  (d/dt of C_LB^T w_L).
        z_dd = ca.SX.sym("z_dd", 3 + ns)
        u_dot = ca.vertcat(z_dd[0:3] - ca.cross(wr, wL_b), z_dd[3:])
        resid = M @ u_dot - rhs
        # Kinematics: theta_dot = 2 vec(q_LB_dot) with q_LB_dot = 1/2 q_LB (x) (0, omega_r).
        q_dot = 0.5 * _qmul(q_LB, ca.vertcat(0, wr))
        th_dot = 2 * q_dot[1:4]
        self.f_resid = ca.Function("resid", [xi, z_dd, w], [resid])
        self.f_thdot = ca.Function("thdot", [xi], [th_dot])
        self._sym = (xi, z_dd, w, resid, th_dot, th, s, wr, sd)
        self.ns = ns

    @functools.cached_property
    def f_jac(self) -> ca.Function:
        """The casadi Jacobians of the residual (the expensive part of a chart: built on
        first use, so ``Method.ANALYTIC`` never pays for them)."""
        xi, z_dd, w, resid, th_dot, th, s, wr, sd = self._sym
        z = ca.vertcat(th, s)
        zd = ca.vertcat(wr, sd)
        return ca.Function(
            "lin_jacobians",
            [xi, z_dd, w],
            [
                ca.jacobian(resid, z_dd),
                ca.jacobian(resid, zd),
                ca.jacobian(resid, z),
                ca.jacobian(resid, w),
                ca.jacobian(th_dot, wr),
                ca.jacobian(th_dot, th),
            ],
        )


#: the linearisation charts, per plant object and reference (:mod:`acs.memo`)
_CHARTS: Memo[_Chart] = Memo("model.charts", maxsize=4)  # a chart holds its plant: few


def _chart(plant: NonlinearPlant, op: OperatingPoint) -> _Chart:
    """The chart of ``plant`` at ``op``, built once per plant and reference (its casadi
    Jacobians are the expensive part of a linearisation)."""
    return _CHARTS.get(op.reference, lambda: _Chart(plant, op), owner=plant)


def trim(plant: NonlinearPlant, op: OperatingPoint, *, method: Method = Method.AD) -> Trim:
    """Static balance at the operating point: modal deflection and holding torques.

    Solves the modal rows of the equations of motion for ``q0`` (Newton, to 1e-14 of the
    modal scale) at the given hinge angles, then reads the bus and hinge torques that cancel
    the remaining static loads. The Newton iteration's stiffness is the casadi Jacobian
    (``Method.AD``) or the analytic second-order form at the current deflection
    (``Method.ANALYTIC``: no automatic differentiation at all); both are the exact
    stiffness, so the trims agree to the iteration's tolerance.
    """
    L = plant.layout
    s0 = np.zeros(L.ns)
    for name, ang in op.hinge_angles.items():
        if name not in L.hinge_names:
            raise ModelError(
                f"hinge angle for {name!r} (--hinge-angle NAME=DEG, or plant.hinge_angles_deg "
                f"of a design file): no hinged appendage of that name; hinged: "
                f"{list(L.hinge_names)}"
            )
        s0[L.hinge_names.index(name)] = ang
    for i, part in enumerate(p for p in plant.parts if p.spec.hinged):
        if part.spec.name not in op.hinge_angles:
            s0[i] = part.spec.phi_ref
    if method is Method.ANALYTIC and op.reference is Reference.INERTIAL:
        return _trim_inertial(plant, s0)
    chart = _chart(plant, op)
    xi = np.zeros(2 * (3 + L.ns))
    zero_dd = np.zeros(3 + L.ns)
    w = np.zeros(L.nw)
    modal = slice(3 + L.nh, 3 + L.ns)
    for _ in range(20):
        xi[3 : 3 + L.ns] = s0
        r = np.array(chart.f_resid(xi, zero_dd, w)).ravel()
        if L.ns == L.nh or np.max(np.abs(r[modal])) < 1e-13 * max(1.0, np.max(np.abs(r))):
            break
        Kqq = _stiffness(plant, chart, xi, s0, method)[modal, modal]
        s0[L.nh :] -= np.linalg.solve(Kqq, r[modal])
    xi[3 : 3 + L.ns] = s0
    r = np.array(chart.f_resid(xi, zero_dd, w)).ravel()
    w0 = np.zeros(3 + L.nh + 3)
    w0[0:3] = -r[0:3]
    w0[3 : 3 + L.nh] = -r[3 : 3 + L.nh]
    return Trim(s0=s0, w0=w0, rate=chart.w_L, R_hat=chart.R_hat, n2=chart.n2)


def _trim_inertial(plant: NonlinearPlant, s0: np.ndarray) -> Trim:
    """The trim about inertial hold without the casadi model. At rest with no reference rate
    (and no gravity gradient: the inertial chart drops it) the residual of the equations of
    motion is the potential's gradient alone, ``(0, k (phi - phi_ref), sym(K_q) eta)``
    (:meth:`NonlinearPlant.mass_rhs_expr`): the modal rows vanish at ``eta = 0`` exactly,
    which is where the Newton iteration of :func:`trim` stops at once, and the hinge
    torques hold the springs. Same trim as the casadi route (tests/model/
    test_linearise_analytic.py compares them)."""
    L = plant.layout
    w0 = np.zeros(3 + L.nh + 3)
    hinged = [p for p in plant.parts if p.spec.hinged]
    for i, part in enumerate(hinged):
        w0[3 + i] = -part.spec.k_spring * (s0[i] - part.spec.phi_ref)
    s0 = s0.copy()
    s0[L.nh :] = 0.0
    return Trim(s0=s0, w0=w0, rate=np.zeros(3), R_hat=None, n2=0.0)


def _stiffness(
    plant: NonlinearPlant, chart: _Chart, xi: np.ndarray, s0: np.ndarray, method: Method
) -> np.ndarray:
    """``K`` of the second-order form at shape ``s0`` (by ``method``; see :func:`trim`)."""
    if method is Method.AD:
        zero_dd, w = np.zeros(3 + plant.layout.ns), np.zeros(plant.layout.nw)
        return np.array(chart.f_jac(xi, zero_dd, w)[2])
    tr = Trim(
        s0=s0.copy(),
        w0=np.zeros(6 + plant.layout.nh),
        rate=chart.w_L,
        R_hat=chart.R_hat,
        n2=chart.n2,
    )
    return analytic_second_order(chart.plant, tr).K


def _linear_w(plant: NonlinearPlant, w0: np.ndarray) -> np.ndarray:
    """Nonlinear input vector from linear inputs (T_bus, M_e, T_dist) (no external force)."""
    L = plant.layout
    w = np.zeros(L.nw)
    w[0 : 3 + L.nh] = w0[0 : 3 + L.nh]
    w[3 + L.nh : 6 + L.nh] = w0[3 + L.nh :]
    return w


def jacobian_second_order(plant: NonlinearPlant, op: OperatingPoint, tr: Trim) -> SecondOrder:
    """``M z'' + D z' + K z = B w`` by automatic differentiation of the nonlinear model."""
    L = plant.layout
    chart = _chart(plant, op)
    xi = np.zeros(2 * (3 + L.ns))
    xi[3 : 3 + L.ns] = tr.s0
    w = _linear_w(plant, tr.w0)
    Mz, Dz, Kz, Bw, _, _ = (np.array(a) for a in chart.f_jac(xi, np.zeros(3 + L.ns), w))
    # Map nonlinear inputs (T, M_e, T_ext, F_ext) onto linear ones (T, M_e, T_dist).
    B = -np.hstack([Bw[:, 0 : 3 + L.nh], Bw[:, 3 + L.nh : 6 + L.nh]])
    return check_finite(SecondOrder(M=Mz, D=Dz, K=Kz, B=B), plant, "automatic differentiation")


def check_finite(so: SecondOrder, plant: NonlinearPlant, route: str) -> SecondOrder:
    """``so`` unchanged, or :class:`AcsNumericalError` naming the first non-finite entry.

    The inputs were checked finite when the model was read: a NaN or inf here is a failed
    computation (not bad input), named by matrix, row and column coordinate.
    """
    L = plant.layout
    coords = ["theta_x", "theta_y", "theta_z"]
    coords += [f"{h}_phi" for h in L.hinge_names]
    coords += [
        f"{a}_q{j + 1}" for k, a in enumerate(L.appendage_names) for j in range(L.n_modes[k])
    ]
    for name in ("M", "D", "K", "B"):
        bad = np.argwhere(~np.isfinite(getattr(so, name)))
        if bad.size:
            i, j = (int(v) for v in bad[0])
            col = f"input {j}" if name == "B" else repr(coords[j] if j < len(coords) else j)
            raise AcsNumericalError(
                f"linearisation by {route} gave a non-finite {name}[{i}, {j}] "
                f"(row {coords[i] if i < len(coords) else i!r}, {col}): "
                f"{getattr(so, name)[i, j]}",
                where=plant.sc.source or plant.sc.name,
            )
    return so


def analytic_second_order(plant: NonlinearPlant, tr: Trim) -> SecondOrder:
    """The same from the analytic form (docs/dynamics.md §5)."""
    so = second_order_model(
        plant.sc,
        plant.parts,
        tr.s0,
        exact=plant.formulation is Formulation.EXACT,
        w0=tr.rate if np.any(tr.rate) else None,
        R_hat=tr.R_hat,
        n2_gg=tr.n2 if plant.gravity_gradient and tr.R_hat is not None else 0.0,
    )
    return check_finite(so, plant, "the analytic form")


@dataclass(frozen=True, kw_only=True)
class LinearModel:
    """A linearised plant: the named state space plus what produced it.

    ``ss`` holds the matrices and names without python-control; :attr:`sys` is the same system
    as a ``control.StateSpace``, built (and python-control imported) on first use."""

    ss: NamedStateSpace
    second_order: SecondOrder
    trim: Trim
    reference: Reference
    formulation: Formulation
    method: Method
    layout: Layout
    warnings: tuple[str, ...] = ()

    @functools.cached_property
    def sys(self) -> ct.StateSpace:
        """The plant as a python-control ``StateSpace`` (converted once, on first use)."""
        return self.ss.to_control()

    @property
    def roles(self) -> StateRoles:
        """Role of every state of :attr:`sys`, from :attr:`layout` (:mod:`acs.model.roles`)."""
        return state_roles(self.layout)

    def indices(self, *roles: Role, owner: str | None = None) -> list[int]:
        """State indices of the given roles, e.g. ``lin.indices(Role.MODAL_RATE)``."""
        return self.roles.indices(*roles, owner=owner)


def state_order(plant: NonlinearPlant) -> tuple[np.ndarray, list[str]]:
    """Permutation from ``(z, z_dot)`` to spec order, and the state names."""
    L = plant.layout
    nz = 3 + L.ns
    idx = list(range(3)) + list(range(nz, nz + 3))
    names = [f"theta_{a}" for a in "xyz"] + [f"omega_{a}" for a in "xyz"]
    for i, h in enumerate(L.hinge_names):
        idx += [3 + i, nz + 3 + i]
        names += [f"{h}_phi", f"{h}_phi_dot"]
    for k, a in enumerate(L.appendage_names):
        sl = L.modal_slice(k)
        idx += list(range(3 + sl.start, 3 + sl.stop)) + list(
            range(nz + 3 + sl.start, nz + 3 + sl.stop)
        )
        n = L.n_modes[k]
        names += [f"{a}_q{j + 1}" for j in range(n)] + [f"{a}_q{j + 1}_dot" for j in range(n)]
    return np.array(idx), names


def to_state_space(
    plant: NonlinearPlant,
    so: SecondOrder,
    *,
    name: str,
    pointing: bool = True,
    s0: np.ndarray | None = None,
) -> NamedStateSpace:
    """First-order named state space in spec order from the second-order form."""
    L = plant.layout
    nz = 3 + L.ns
    X = np.linalg.solve(so.M, np.hstack([so.K, so.D, so.B]))  # one factorisation of M
    Minv_K, Minv_D, Minv_B = X[:, :nz], X[:, nz : 2 * nz], X[:, 2 * nz :]
    A_n = np.block([[np.zeros((nz, nz)), np.eye(nz)], [-Minv_K, -Minv_D]])
    B_n = np.vstack([np.zeros((nz, so.B.shape[1])), Minv_B])
    perm, states = state_order(plant)
    A = A_n[np.ix_(perm, perm)]
    B = B_n[perm]
    C_rows, outputs = [], []
    n_x = 2 * nz
    eye = np.eye(n_x)
    C_rows += list(eye)  # every state is an output
    outputs += list(states)
    if pointing:
        C_p, names_p = pointing_outputs(plant, perm, s0)
        C_rows += list(C_p)
        outputs += names_p
    C = np.array(C_rows).reshape(len(outputs), n_x)
    D = np.zeros((C.shape[0], B.shape[1]))
    inputs = (
        [f"T_{a}" for a in "xyz"] + [f"{h}_M_e" for h in L.hinge_names] + [f"Td_{a}" for a in "xyz"]
    )
    return NamedStateSpace(
        A=A,
        B=B,
        C=C,
        D=D,
        state_labels=tuple(states),
        input_labels=tuple(inputs),
        output_labels=tuple(outputs),
        name=name,
    )


def pointing_outputs(
    plant: NonlinearPlant, perm: np.ndarray, s0: np.ndarray | None = None
) -> tuple[np.ndarray, list[str]]:
    """Small rotation of each pointing node in bus axes: ``theta + e phi + C(phi0) Phi_r q``.

    (Rows over the spec-ordered state.) The elastic rotation uses the node's rotational
    mode shapes, rotated into bus axes at the operating hinge angles ``s0[:nh]`` (default:
    each hinge's ``phi_ref``); the hinge rotation counts for hinged appendages.
    """
    L = plant.layout
    nz = 3 + L.ns
    rows, names = [], []
    ih = 0
    for k, part in enumerate(plant.parts):
        app = part.spec
        C = app.dcm(None if s0 is None or not app.hinged else float(s0[ih]))
        for out, node in app.pointing_nodes.items():
            i = int(np.flatnonzero(app.modes.node_ids == node)[0])
            R = np.zeros((3, 2 * nz))
            R[:, 0:3] = np.eye(3)
            if app.hinged:
                R[:, 3 + ih] = app.axis
            sl = L.modal_slice(k)
            R[:, 3 + sl.start : 3 + sl.stop] = C @ app.modes.phi_r[i][:, part.keep]
            rows.append(R[:, perm])
            names += [f"{app.name}_{out}_{a}" for a in "xyz"]
        if app.hinged:
            ih += 1
    if not rows:
        return np.zeros((0, 2 * nz)), []
    return np.vstack(rows), names


def check_mass_matrix(sc: Spacecraft, M: np.ndarray) -> None:
    """Raise :class:`ModelError` unless the coupled mass matrix is positive definite in
    double precision (scaled to a unit diagonal; a Cholesky factorisation must succeed and
    the smallest eigenvalue exceed 1e-13). Data spanning too many orders of magnitude
    (node positions of 1e40 m, an appendage 1e40 times the bus) fail here, named, rather
    than as a singular solve later."""
    with np.errstate(all="ignore"):
        d = np.sqrt(np.abs(np.diag(M)))
        ok = bool(np.all(np.isfinite(M)) and np.all(d > 0.0))
        lam = np.nan
        if ok:
            Ms = M / np.outer(d, d)
            try:
                np.linalg.cholesky(0.5 * (Ms + Ms.T))
                lam = float(np.linalg.eigvalsh(0.5 * (Ms + Ms.T))[0])
            except np.linalg.LinAlgError:
                ok = False
            ok = ok and lam > 1e-13
    if not ok:
        names = ", ".join(repr(a.name) for a in sc.appendages) or "none"
        raise ModelError(
            "the coupled mass matrix is not positive definite to double precision "
            f"(smallest scaled eigenvalue {lam:.3g}): the bus and appendage data (appendages "
            f"{names}) span too many orders of magnitude; check positions, masses and "
            "inertias for unit mistakes",
            where=sc.source or None,
        )


def linearise(
    plant: NonlinearPlant,
    op: OperatingPoint | None = None,
    *,
    method: Method = Method.AD,
    name: str = "plant",
) -> LinearModel:
    """Linearise ``plant`` at ``op`` (trimmed) and return a named ``StateSpace``
    (:class:`ModelError` if the coupled mass matrix is not positive definite:
    :func:`check_mass_matrix`)."""
    op = op or OperatingPoint()
    tr = trim(plant, op, method=method)
    so = (
        jacobian_second_order(plant, op, tr)
        if method is Method.AD
        else analytic_second_order(plant, tr)
    )
    check_mass_matrix(plant.sc, so.M)
    ss = to_state_space(plant, so, name=name, s0=tr.s0)
    return LinearModel(
        ss=ss,
        second_order=so,
        trim=tr,
        reference=op.reference,
        formulation=plant.formulation,
        method=method,
        layout=plant.layout,
        warnings=plant.warnings,
    )


__all__ = [
    "LinearModel",
    "Method",
    "OperatingPoint",
    "Reference",
    "Role",
    "StateRoles",
    "Trim",
    "check_mass_matrix",
    "linearise",
    "skew",
]
