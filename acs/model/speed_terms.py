"""Velocity-dependent terms of the nonlinear equations in closed form (docs/dynamics.md §4).

:mod:`acs.model.nonlinear` writes ``M(s) u_dot = [-omega x p_w ; dT/ds] - (dM/dt) u + ...``.
Differentiating the assembled ``M(s)`` (casadi ``gradient``/``jtimes``) costs about twice
the mass matrix itself; here the same terms are written per appendage in its own frame, from
the modal invariants, without forming ``dM/ds``.

Per appendage (frame ``C(phi) = R(e, phi) C_b0``, interface point ``p`` from the bus CoM,
``e_hat = C^T e`` constant) the local speeds are ``w = (v_P, omega_a, q_dot)`` with
``v_P = C^T (v + omega x p)``, ``omega_a = C^T omega + e_hat phi_dot`` and the kinetic
energy ``1/2 w^T N(q) w``, ``N = [[m I, -[S x], P_t], [[S x], I(q), H(q)], [P_t^T, H^T, M_q]]``
(docs/linearisation.md). With ``G`` the map ``(v, u) -> w``:

* ``dC/dphi = [e x] C`` gives ``dw/dphi = (-e_hat x v_P, -e_hat x omega_a, 0)`` and
  ``(dG/dphi)^T F = G^T (e_hat x F_v, e_hat x F_w, 0)``;
* ``dT/dphi = -e_hat . (v_P x L_v + omega_a x L_w)`` (``L = N w`` the local momenta),
  ``dT/dq_j = P_t[:, j] . (v_P x omega_a) + 1/2 omega_a^T dI/dq_j omega_a
  + omega_a^T H1_j q_dot``;
* ``(dM/dt) u = G^T l`` with ``l = phi_dot (e_hat x L_v, e_hat x L_w, 0) + N_dot w
  + N phi_dot (-e_hat x v_P, -e_hat x omega_a, 0)``.

Exact form (translation eliminated): ``M = P^T M_full P`` with ``P = [-B/m; I]``, so by the
envelope theorem ``p = M u`` and ``dT/ds`` are those of the full system at the bus velocity
``v* = -b/m`` (``b = B u``, zero total linear momentum), and ``(dM/dt) u = P^T M_full_dot
(v*, u)`` (the ``P_dot`` terms vanish because ``M_full P = [0; M]``): the ``v`` row
``z = sum C l_v`` is folded back as ``- B^T z / m = - sum G^T N (C^T z / m, 0, 0)``.
Small-mass form: ``v* = 0`` and no fold-back.

The quadratic ``q``-dependence shares one set of products per appendage: ``z_ab = Z_ab q``
(``Z_ab`` the ``I2[:, :, a, b]`` block, symmetrised; six pairs) gives ``I(q)``, its
``q``-gradient along ``omega_a`` and its rate; ``H1_a^T q`` gives ``H(q)``; ``H1_a q_dot``
gives the gyroscopic ``H1`` terms (``H1`` is antisymmetric in its mode indices for nodal
data, which drops two more products; other data take the general path).

``tests/model/test_speed_terms.py`` checks all of it against the automatic-differentiation
construction to 1e-12 relative.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from acs.model.invariants import ModalInvariants
from acs.model.spec import Appendage, skew

PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def _dm(a: np.ndarray) -> ca.DM:
    return ca.DM(np.asarray(a, dtype=float))


def _mv(A: np.ndarray, x: ca.SX) -> ca.SX:
    """Constant matrix times an SX vector (exact zeros skipped by casadi)."""
    return ca.mtimes(_dm(A), x)


def hinge_dcm(e: np.ndarray, C0: np.ndarray, phi: ca.SX) -> ca.SX:
    """``C_BP(phi) = R(e, phi) C_b0`` (docs/dynamics.md §1)."""
    E = ca.DM(skew(e))
    return (ca.DM.eye(3) + ca.sin(phi) * E + (1 - ca.cos(phi)) * (E @ E)) @ ca.DM(C0)


@dataclass(frozen=True)
class AppendageConstants:
    """Numeric data of one appendage as the closed-form terms use it."""

    n: int
    mass: float
    p: np.ndarray  #: interface point from the bus CoM, bus axes
    C0: np.ndarray
    e: np.ndarray | None  #: hinge axis, bus axes (hinged only)
    e_hat: np.ndarray | None  #: hinge axis, appendage axes
    S0: np.ndarray
    I0: np.ndarray
    P_t: np.ndarray
    P_r: np.ndarray
    I1: dict[tuple[int, int], np.ndarray] | None  #: pair -> (n,) ``I1[:, a, b]``
    Z: dict[tuple[int, int], np.ndarray] | None  #: pair -> (n, n) symmetrised ``I2`` block
    H1_T: list[np.ndarray] | None  #: ``H1[:, a, :].T`` (l, k)
    H1: list[np.ndarray] | None  #: ``H1[:, a, :]`` (k, l)
    H1_antisym: bool

    @staticmethod
    def of(app: Appendage, inv: ModalInvariants, bus_com: np.ndarray) -> AppendageConstants:
        n = inv.n_modes
        I1 = Z = H1 = H1_T = None
        antisym = False
        if inv.complete and n:
            I1 = {}
            Z = {}
            for a, b in PAIRS:
                I1[a, b] = 0.5 * (inv.I1[:, a, b] + inv.I1[:, b, a])
                blk = 0.5 * (inv.I2[:, :, a, b] + inv.I2[:, :, b, a])
                Z[a, b] = 0.5 * (blk + blk.T)
            H1 = [np.ascontiguousarray(inv.H1[:, a, :]) for a in range(3)]
            H1_T = [h.T.copy() for h in H1]
            antisym = all(np.array_equal(h, -h.T) for h in H1)
        e = e_hat = None
        if app.hinged:
            e = np.asarray(app.axis, float)
            e_hat = app.C_b0.T @ e
        return AppendageConstants(
            n=n,
            mass=float(inv.mass),
            p=np.asarray(app.point - bus_com, float),
            C0=np.asarray(app.C_b0, float),
            e=e,
            e_hat=e_hat,
            S0=np.asarray(inv.S0, float),
            I0=np.asarray(inv.I0, float),
            P_t=np.asarray(inv.P_t, float),
            P_r=np.asarray(inv.P_r, float),
            I1=I1,
            Z=Z,
            H1_T=H1_T,
            H1=H1,
            H1_antisym=antisym,
        )


def _sym3(entries: dict[tuple[int, int], ca.SX]) -> ca.SX:
    """Symmetric 3 x 3 SX from its six upper entries (the lower ones are the same nodes)."""
    M = ca.SX.zeros(3, 3)
    for (a, b), v in entries.items():
        M[a, b] = v
        M[b, a] = v
    return M


class AppendageState:
    """SX expressions of one appendage at shape ``(phi, q)``: ``C``, ``S``, ``I``, ``H``."""

    def __init__(self, k: AppendageConstants, eta: ca.SX, phi: ca.SX | None) -> None:
        self.k = k
        self.eta = eta
        self.C = hinge_dcm(k.e, k.C0, phi) if k.e is not None else _dm(k.C0)
        n = k.n
        self.S = _dm(k.S0) + (_mv(k.P_t, eta) if n else 0)
        if k.Z is not None:
            self.z = {ab: _mv(k.Z[ab], eta) for ab in PAIRS}
            self.HT_q = [_mv(h, eta) for h in k.H1_T]  # H1_a^T q: rows of H(q) - P_r
            I_ent = {
                ab: k.I0[ab] + ca.dot(_dm(k.I1[ab]), eta) + ca.dot(eta, self.z[ab]) for ab in PAIRS
            }
            self.I = _sym3(I_ent)
            self.H = _dm(k.P_r) + ca.horzcat(*self.HT_q).T
        else:
            self.z = None
            self.HT_q = None
            self.I = ca.SX(_dm(k.I0))
            self.H = ca.SX(_dm(k.P_r))


def speed_terms(
    parts: list[tuple[AppendageState, int | None, slice]],
    u: ca.SX,
    J_bus: np.ndarray,
    m_tot: float,
    exact: bool,
) -> tuple[ca.SX, ca.SX]:
    """``(p_w, h)``: the attitude momentum ``(M u)_w`` and the speed-dependent right-hand
    side ``h = [-omega x p_w ; dT/ds] - (dM/dt) u`` (length ``nu``).

    ``parts``: per appendage its state, hinge index (or ``None``) and modal slice in ``s``.
    """
    nu = u.shape[0]
    omega, s_dot = u[0:3], u[3:]
    # Pass 1: local speeds at v = 0 and the first-moment rate b = B u.
    loc = [_local_speeds(st, ih, sl, omega, s_dot) for st, ih, sl in parts]
    b = ca.SX.zeros(3, 1)
    if exact:
        for (st, _, _), sp in zip(parts, loc, strict=True):
            b += ca.mtimes(st.C, sp.L0v)
    v_star = -b / m_tot if exact else None
    # Pass 2: momenta, dT/ds and the local (dM/dt) u vectors.
    dTds = ca.SX.zeros(nu - 3, 1)
    p_w = ca.mtimes(_dm(J_bus), omega)
    ells = []
    z_v = ca.SX.zeros(3, 1)
    for (st, ih, sl), sp in zip(parts, loc, strict=True):
        dp, ell = _momentum_and_rates(st, ih, sl, sp, v_star, dTds)
        p_w += dp
        if exact:
            z_v += ca.mtimes(st.C, ell[0])
        ells.append(ell)
    # Pass 3: fold the v row back (exact form) and project with G^T.
    Mdu = ca.SX.zeros(nu, 1)
    for (st, ih, sl), (ell_v, ell_w, ell_q) in zip(parts, ells, strict=True):
        k, C, S = st.k, st.C, st.S
        if exact:
            y = ca.mtimes(C.T, z_v) / m_tot
            ell_v = ell_v - k.mass * y
            ell_w = ell_w - ca.cross(S, y)
            if k.n:
                ell_q = ell_q - ca.mtimes(_dm(k.P_t).T, y)
        Mdu[0:3] += ca.cross(_dm(k.p), ca.mtimes(C, ell_v)) + ca.mtimes(C, ell_w)
        if ih is not None:
            Mdu[3 + ih] += ca.dot(_dm(k.e_hat), ell_w)
        if k.n:
            Mdu[3 + sl.start : 3 + sl.stop] += ell_q
    h = ca.vertcat(-ca.cross(omega, p_w), dTds) - Mdu
    return p_w, h


@dataclass(frozen=True, kw_only=True)
class _Speeds:
    """One appendage's local speeds at ``v = 0``: ``C^T``, its angular rate ``w_a``, the
    hinge rate ``phid`` (or ``None``), the interface speed ``v0``, the modal rates ``qd``,
    ``P_t q_dot`` and the linear momentum ``L0v`` at ``v = 0``."""

    CT: ca.SX
    w_a: ca.SX
    phid: ca.SX | None
    v0: ca.SX
    qd: ca.SX | None
    Ptqd: ca.SX
    L0v: ca.SX


def _local_speeds(
    st: AppendageState, ih: int | None, sl: slice, omega: ca.SX, s_dot: ca.SX
) -> _Speeds:
    """Pass 1 of :func:`speed_terms` for one appendage."""
    k, C = st.k, st.C
    CT = C.T
    w_a = ca.mtimes(CT, omega)
    phid = None
    if ih is not None:
        phid = s_dot[ih]
        w_a = w_a + _dm(k.e_hat) * phid
    v0 = ca.mtimes(CT, ca.cross(omega, _dm(k.p)))
    qd = s_dot[sl] if k.n else None
    Ptqd = _mv(k.P_t, qd) if k.n else ca.SX.zeros(3, 1)
    L0v = k.mass * v0 + ca.cross(w_a, st.S) + Ptqd
    return _Speeds(CT=CT, w_a=w_a, phid=phid, v0=v0, qd=qd, Ptqd=Ptqd, L0v=L0v)


def _momentum_and_rates(
    st: AppendageState,
    ih: int | None,
    sl: slice,
    sp: _Speeds,
    v_star: ca.SX | None,
    dTds: ca.SX,
) -> tuple[ca.SX, list[ca.SX | None]]:
    """Pass 2 of :func:`speed_terms` for one appendage: its attitude momentum, its ``dT/ds``
    rows (added into ``dTds`` in place) and its local ``(dM/dt) u`` vectors
    ``[ell_v, ell_w, ell_q]`` (``ell_q`` ``None`` without modes)."""
    k, C, S, I, H = st.k, st.C, st.S, st.I, st.H
    w_a, phid, qd, Ptqd = sp.w_a, sp.phid, sp.qd, sp.Ptqd
    if v_star is not None:  # the exact form: the bus translates
        dv = ca.mtimes(sp.CT, v_star)
        v_t = sp.v0 + dv
        Lv = sp.L0v + k.mass * dv
    else:
        v_t, Lv = sp.v0, sp.L0v
    if k.n:
        if st.HT_q is not None:
            Hqd = _mv(k.P_r, qd) + ca.vertcat(*[ca.dot(t, qd) for t in st.HT_q])
        else:
            Hqd = _mv(k.P_r, qd)
    else:
        Hqd = ca.SX.zeros(3, 1)
    Lw = ca.cross(S, v_t) + ca.mtimes(I, w_a) + Hqd
    dp = ca.cross(_dm(k.p), ca.mtimes(C, Lv)) + ca.mtimes(C, Lw)
    # dT/ds
    if ih is not None:
        dTds[ih] += -ca.dot(_dm(k.e_hat), ca.cross(v_t, Lv) + ca.cross(w_a, Lw))
    ell_v = ca.SX.zeros(3, 1)
    ell_w = ca.SX.zeros(3, 1)
    ell_q = ca.SX.zeros(k.n, 1) if k.n else None
    if k.n:
        g = ca.mtimes(_dm(k.P_t).T, ca.cross(v_t, w_a))
        if k.Z is not None:
            ww = {(a, c): w_a[a] * w_a[c] for a, c in PAIRS}
            r = [_mv(h, qd) for h in k.H1]  # H1_a q_dot
            rT = [-x for x in r] if k.H1_antisym else [_mv(h, qd) for h in k.H1_T]
            for a, c in PAIRS:
                f = 1.0 if a == c else 2.0
                g += (0.5 * f * ww[a, c]) * _dm(k.I1[a, c]) + (f * ww[a, c]) * st.z[a, c]
            for a in range(3):
                g += w_a[a] * r[a]
            # N_dot w: S_dot = P_t q_dot, I_dot, H_dot.
            Id = _sym3({ab: ca.dot(_dm(k.I1[ab]), qd) + 2.0 * ca.dot(qd, st.z[ab]) for ab in PAIRS})
            ell_w += ca.mtimes(Id, w_a)
            if not k.H1_antisym:
                ell_w += ca.vertcat(*[ca.dot(qd, x) for x in r])
            ell_q += w_a[0] * rT[0] + w_a[1] * rT[1] + w_a[2] * rT[2]
        dTds[sl] += g
        ell_v += -ca.cross(Ptqd, w_a)
        ell_w += ca.cross(Ptqd, v_t)
    if ih is not None:
        eh = _dm(k.e_hat)
        dv_l = -phid * ca.cross(eh, v_t)
        dw_l = -phid * ca.cross(eh, w_a)
        ell_v += phid * ca.cross(eh, Lv) + k.mass * dv_l + ca.cross(dw_l, S)
        ell_w += phid * ca.cross(eh, Lw) + ca.cross(S, dv_l) + ca.mtimes(I, dw_l)
        if k.n:
            ell_q += ca.mtimes(_dm(k.P_t).T, dv_l) + ca.mtimes(H.T, dw_l)
    return dp, [ell_v, ell_w, ell_q]


def external_force_shape_load(
    parts: list[tuple[AppendageState, int | None, slice]], F_body: ca.SX, ns: int, m_tot: float
) -> ca.SX:
    """``(dc/ds)^T F`` with ``c = f / m`` the system-CoM offset (exact form)."""
    out = ca.SX.zeros(ns, 1)
    for st, ih, sl in parts:
        k = st.k
        CtF = ca.mtimes(st.C.T, F_body)
        if k.n:
            out[sl] += ca.mtimes(_dm(k.P_t).T, CtF) / m_tot
        if ih is not None:
            out[ih] += ca.dot(_dm(k.e_hat), ca.cross(st.S, CtF)) / m_tot
    return out


def gravity_gradient_shape_load(
    parts: list[tuple[AppendageState, int | None, slice]],
    G: ca.SX,
    c: ca.SX,
    ns: int,
) -> ca.SX:
    """``d/ds <G, J_c(s)>`` for symmetric ``G`` (``V_gg = <G, J_c>``); ``c`` the system-CoM
    offset from the bus CoM (zero for the small-mass form)."""
    out = ca.SX.zeros(ns, 1)
    trG = G[0, 0] + G[1, 1] + G[2, 2]
    for st, ih, sl in parts:
        k, C = st.k, st.C
        d = _dm(k.p) - c
        kappa = 2.0 * trG * d - 2.0 * ca.mtimes(G, d)
        Ct_kappa = ca.mtimes(C.T, kappa)
        Gk = ca.mtimes(C.T, ca.mtimes(G, C))
        if k.n:
            g = ca.mtimes(_dm(k.P_t).T, Ct_kappa)
            if k.Z is not None:
                for a, b in PAIRS:
                    f = 1.0 if a == b else 2.0
                    g += (f * Gk[a, b]) * _dm(k.I1[a, b]) + (2.0 * f * Gk[a, b]) * st.z[a, b]
            out[sl] += g
        if ih is not None:
            E = _dm(skew(k.e_hat))
            D = ca.mtimes(Gk, E) - ca.mtimes(E, Gk)
            out[ih] += ca.dot(ca.vec(D), ca.vec(st.I)) + ca.dot(
                _dm(k.e_hat), ca.cross(st.S, Ct_kappa)
            )
    return out
