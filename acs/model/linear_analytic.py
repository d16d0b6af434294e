"""Analytic linearised equations (docs/dynamics.md §5), written in numpy from the modal invariants.

Second-order form in generalised coordinates ``z = (theta, s)`` (small attitude rotation
vector relative to the reference frame, hinge angles, modal coordinates) and ``z_dot =
(omega_r, s_dot)`` (rates relative to the reference frame)::

    M0 z'' + D z' + K z = B w,      w = (T_bus, M_e, T_dist)

About inertial hold (``w0 = 0``) this is the seed's form: ``M0`` holds
``J, S_wphi e, S_wa, S_wp, J_phi, S_phip, M_a, M_p`` (with the ``1/m`` corrections in the
exact form), ``D = diag(0, c_phi, M_q D_q)``, ``K = diag(0, k_phi, M_q Omega^2)``. About LVLH
pointing (reference rate ``w0`` in bus axes, nadir ``R``) the gyroscopic, centrifugal and
gravity-gradient terms are added (derivation in ``docs/linearisation.md``): with
``N[:, j] = dM/ds_j [w0; 0]`` and ``h0 = J0 w0``,

* inertia/gyroscopic: ``D += M0 W + N P_s`` plus ``-[h0x] + [w0x] M0`` on the attitude rows
  and ``-N^T`` on the shape rows (``W`` maps ``theta`` to ``[w0 x theta; 0]``);
* stiffness: gravity-gradient torque stiffness ``3n^2(-[J0R x][R x] + [R x] J0 [R x])``,
  centrifugal ``-1/2 w0^T d2J w0`` and gravity-gradient ``n^2/2 (3R^T d2J R - tr d2J)`` on
  the shape coordinates, and their couplings.

The derivatives of ``J(s)``, ``M(s)`` are exact (:mod:`acs.model.jet`), not from casadi.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from acs.model.jet import Jet, cross, dot, outer, times_identity
from acs.model.nonlinear import PlantPart
from acs.model.spec import FloatArray, Spacecraft, skew


@dataclass(frozen=True, kw_only=True)
class SecondOrder:
    """``M z'' + D z' + K z = B w`` with ``z = (theta, s)``; inputs ``(T_bus, M_e, T_dist)``."""

    M: FloatArray
    D: FloatArray
    K: FloatArray
    B: FloatArray


def _matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    return np.einsum("...ij,...j->...i", A, x)


def _mv(a: Jet, b: Jet) -> Jet:
    from acs.model.jet import bilinear

    return bilinear(_matvec, a, b)


def _embed_col(j: Jet, n_cols: int, cols: slice) -> Jet:
    """Place a (3, k) jet into columns ``cols`` of a (3, n_cols) jet of zeros."""
    n = j.n
    v = np.zeros((3, n_cols))
    d = np.zeros((n, 3, n_cols))
    v[:, cols] = j.v
    d[:, :, cols] = j.d
    if j.dd is None:
        return Jet(v, d, None)
    dd = np.zeros((n, n, 3, n_cols))
    dd[:, :, :, cols] = j.dd
    return Jet(v, d, dd)


def appendage_jets(
    part: PlantPart,
    p: np.ndarray,
    s0: np.ndarray,
    *,
    ns: int,
    hinge_index: int | None,
    modal: slice,
) -> tuple[Jet, Jet, Jet, np.ndarray, np.ndarray]:
    """Bus-frame quantities of one appendage about the bus CoM, as jets over its own
    coordinates (its hinge angle, then its modes: ``idx`` into ``s``; the appendage depends
    on no other shape coordinate, so derivatives along them vanish).

    Returns ``f`` (first moment, (3,)), ``J_O`` (inertia, (3, 3)), ``g`` (the
    ``M_{omega, s_dot}`` coupling restricted to the columns ``idx``, (3, n_loc)), ``M_ss``
    (its own speed block on ``idx``, (n_loc, n_loc)) and ``idx``. Jets over the appendage's
    ``n_loc`` coordinates instead of all ``ns``: the second derivatives of ``g`` are
    ``n_loc^3`` instead of ``ns^3`` numbers.
    """
    del ns
    idx = np.concatenate(
        [[hinge_index] if hinge_index is not None else [], np.arange(modal.start, modal.stop)]
    ).astype(np.int64)
    s_loc = s0[idx]
    hinge_loc = 0 if hinge_index is not None else None
    h = 0 if hinge_index is None else 1
    modal_loc = slice(h, h + part.inv.n_modes)
    f, J_O, g, M_ss = _local_jets(part, p, s_loc, hinge_index=hinge_loc, modal=modal_loc)
    return f, J_O, g, M_ss, idx


def _local_jets(
    part: PlantPart, p: np.ndarray, s0: np.ndarray, *, hinge_index: int | None, modal: slice
) -> tuple[Jet, Jet, Jet, np.ndarray]:
    """:func:`appendage_jets` over the appendage's own coordinates ``s0`` (hinge first)."""
    ns = s0.size
    app, inv = part.spec, part.inv
    n = inv.n_modes
    eta = s0[modal]
    # Rotation C(phi) = R(e, phi) C_b0 and its derivatives dC = [e x] C, d2C = [e x]^2 C.
    C = Jet.const(app.C_b0, ns)
    if hinge_index is not None:
        E = skew(app.axis)
        phi = s0[hinge_index]
        Cv = (np.eye(3) + np.sin(phi) * E + (1 - np.cos(phi)) * E @ E) @ app.C_b0
        C.v[...] = Cv
        C.d[hinge_index] = E @ Cv
        C.dd[hinge_index, hinge_index] = E @ E @ Cv
    S = Jet.const(inv.S0 + inv.P_t @ eta, ns)
    S.d[modal] = inv.P_t.T
    I_loc = Jet.const(inv.I0, ns)
    H = Jet.const(inv.P_r, ns)
    if inv.complete and n:
        I_loc.v[...] += np.einsum("k,kab->ab", eta, inv.I1) + np.einsum(
            "k,l,klab->ab", eta, eta, inv.I2
        )
        I_loc.d[modal] = inv.I1 + 2.0 * np.einsum("l,klab->kab", eta, inv.I2)
        I_loc.dd[modal, modal] = 2.0 * inv.I2
        H.v[...] += np.einsum("k,kal->al", eta, inv.H1)
        H.d[modal] = inv.H1
    P = Jet.const(p, ns)
    CS = _mv(C, S)
    f = P.scale(inv.mass) + CS
    # J_O = C I C^T + m K(p, p) + 2 (p.CS) I - p CS^T - CS p^T   (dynamics.md §2)
    J_O = (C @ I_loc) @ C.T + Jet.const(inv.mass * (p @ p * np.eye(3) - np.outer(p, p)), ns)
    J_O = J_O + times_identity(dot(P, CS)).scale(2.0) - outer(P, CS) - outer(CS, P)
    # g (the M_{omega, s_dot} coupling) is needed to first order only: first-order jets,
    # no (n, n, 3, n) second derivatives.
    g = Jet.const(np.zeros((3, ns)), ns, first_order=True)
    C1, CS1, P1 = C.first(), CS.first(), P.first()
    M_ss = np.zeros((ns, ns))
    if n:
        Pt = Jet.const(inv.P_t, ns, first_order=True)
        W = Jet.const(skew(p), ns, first_order=True) @ (C1 @ Pt) + C1 @ H.first()
        g = g + _embed_col(W, ns, modal)
        M_ss[modal, modal] = inv.M_q
    if hinge_index is not None:
        e = Jet.const(app.axis, ns, first_order=True)
        e_hat = app.C_b0.T @ app.axis
        w_phi = cross(P1, cross(e, CS1)) + _mv(
            C1 @ I_loc.first(), Jet.const(e_hat, ns, first_order=True)
        )
        col = Jet(w_phi.v[:, None], w_phi.d[..., None], None)
        g = g + _embed_col(col, ns, slice(hinge_index, hinge_index + 1))
        M_ss[hinge_index, hinge_index] = e_hat @ I_loc.v @ e_hat
        if n:
            M_ss[hinge_index, modal] = e_hat @ H.v
            M_ss[modal, hinge_index] = e_hat @ H.v
    return f, J_O, g, M_ss


def _scatter_add(total: Jet, part: Jet, idx: np.ndarray, *, columns: bool = False) -> None:
    """``total += part`` in place, ``part`` a jet over the coordinates ``idx`` of ``total``'s
    (``columns``: its last axis is over ``idx`` too, as for ``g``, a first-order jet)."""
    if columns:
        total.v[:, idx] += part.v
        total.d[np.ix_(idx, np.arange(3), idx)] += part.d
        return
    total.v[...] += part.v
    total.d[idx] += part.d
    total.dd[np.ix_(idx, idx)] += part.dd


def second_order_model(
    sc: Spacecraft,
    parts: tuple[PlantPart, ...],
    s0: np.ndarray,
    *,
    exact: bool,
    w0: np.ndarray | None = None,
    R_hat: np.ndarray | None = None,
    n2_gg: float = 0.0,
) -> SecondOrder:
    """Linearised equations about ``theta = 0, s = s0``, reference rate ``w0`` (bus axes).

    Parameters
    ----------
    s0
        Operating shape coordinates (hinge angles, static modal deflection).
    exact
        Exact free-floating form (``1/m`` corrections) or the small-mass form.
    w0
        Reference angular velocity in bus axes (``None``: inertial hold).
    R_hat, n2_gg
        Unit orbit radius vector in bus axes and ``mu/R^3`` for the gravity-gradient terms
        (``n2_gg = 0``: none).
    """
    nh = sum(p.spec.hinged for p in parts)
    ns = s0.size
    nu = 3 + ns
    m_tot = sc.bus.mass + sum(p.inv.mass for p in parts)
    f, J, g, M_ss, K, D = _assemble(sc, parts, s0)
    B_s = np.moveaxis(f.d, 0, -1)  # (3, ns): d f / d s
    M_ws = g.v
    if exact:
        K_ff = times_identity(dot(f, f)) - outer(f, f)  # K(f, f) = [f x]^T [f x]
        J = J - K_ff.scale(1.0 / m_tot)
        M_ws = M_ws - skew(f.v) @ B_s / m_tot
        M_ss = M_ss - B_s.T @ B_s / m_tot
    M0 = np.zeros((nu, nu))
    M0[0:3, 0:3] = J.v
    M0[0:3, 3:] = M_ws
    M0[3:, 0:3] = M_ws.T
    M0[3:, 3:] = M_ss
    Bz = np.zeros((nu, 3 + nh + 3))
    Bz[0:3, 0:3] = np.eye(3)
    Bz[0:3, 3 + nh :] = np.eye(3)
    for i in range(nh):
        Bz[3 + i, 3 + i] = 1.0
    if w0 is not None and np.any(w0):
        _add_rotating_frame(D, K, M0, f, J, g, w0, m_tot if exact else None)
    if n2_gg and R_hat is not None:
        _add_gravity_gradient(K, J, R_hat, n2_gg)
    return SecondOrder(M=M0, D=D, K=K, B=Bz)


def _assemble(
    sc: Spacecraft, parts: tuple[PlantPart, ...], s0: np.ndarray
) -> tuple[Jet, Jet, Jet, np.ndarray, np.ndarray, np.ndarray]:
    """First moment ``f``, inertia ``J`` and coupling ``g`` jets of the whole spacecraft
    about the bus CoM, the shape speed block ``M_ss``, and the structural ``K``, ``D``."""
    hinged = [i for i, p in enumerate(parts) if p.spec.hinged]
    ns = s0.size
    nu = 3 + ns
    f = Jet.const(np.zeros(3), ns)
    J = Jet.const(sc.bus.J, ns)
    g = Jet(np.zeros((3, ns)), np.zeros((ns, 3, ns)), None)  # first order: g.dd never read
    M_ss = np.zeros((ns, ns))
    K = np.zeros((nu, nu))
    Dm = np.zeros((nu, nu))
    start = len(hinged)
    for k, part in enumerate(parts):
        hi = hinged.index(k) if part.spec.hinged else None
        modal = slice(start, start + part.inv.n_modes)
        start = modal.stop
        fk, Jk, gk, Mk, idx = appendage_jets(
            part, sc_point(sc, part), s0, ns=ns, hinge_index=hi, modal=modal
        )
        _scatter_add(f, fk, idx)
        _scatter_add(J, Jk, idx)
        _scatter_add(g, gk, idx, columns=True)
        M_ss[np.ix_(idx, idx)] += Mk
        K[3 + modal.start : 3 + modal.stop, 3 + modal.start : 3 + modal.stop] = part.inv.K_q
        Dm[3 + modal.start : 3 + modal.stop, 3 + modal.start : 3 + modal.stop] = part.inv.C_q
        if hi is not None:
            K[3 + hi, 3 + hi] = part.spec.k_spring
            Dm[3 + hi, 3 + hi] = part.spec.c_damper
    return f, J, g, M_ss, K, Dm


def _add_rotating_frame(
    D: np.ndarray,
    K: np.ndarray,
    M0: np.ndarray,
    f: Jet,
    J: Jet,
    g: Jet,
    w0: np.ndarray,
    m_tot: float | None,
) -> None:
    """Gyroscopic and centrifugal terms of a reference rate ``w0`` (in place; ``m_tot``:
    the exact form's ``1/m`` corrections, None for the small-mass form)."""
    nu = M0.shape[0]
    ns = nu - 3
    B_s = np.moveaxis(f.d, 0, -1)
    # N[:, j] = dM/ds_j [w0; 0]
    N = np.zeros((nu, ns))
    N[0:3] = (J.d @ w0).T
    N[3:] = np.einsum("jal,a->lj", g.d, w0)  # d_j (g^T w0)[l]
    if m_tot is not None:
        fw = np.cross(f.v, w0)
        dfw = np.cross(f.d, w0)  # (ns, 3): d_j f x w0
        N[3:] += (np.einsum("ljc,c->lj", f.dd, fw) + B_s.T @ dfw.T) / m_tot
    h0 = J.v @ w0
    Wm = np.zeros((nu, nu))
    Wm[0:3, 0:3] = skew(w0)
    Ps = np.zeros((ns, nu))
    Ps[:, 3:] = np.eye(ns)
    Ew = np.zeros((3, nu))
    Ew[:, 0:3] = np.eye(3)
    rot_rows = -skew(h0) @ Ew + skew(w0) @ Ew @ M0  # coefficient of delta-u, attitude rows
    D += M0 @ Wm + N @ Ps
    D[0:3] += rot_rows
    D[3:] -= N.T
    K[0:3] += rot_rows @ Wm + skew(w0) @ N[0:3] @ Ps
    K[3:] += -N.T @ Wm
    K[3:, 3:] -= 0.5 * np.einsum("a,jlab,b->jl", w0, J.dd, w0)  # centrifugal


def _add_gravity_gradient(K: np.ndarray, J: Jet, R_hat: np.ndarray, n2_gg: float) -> None:
    """Gravity-gradient torque stiffness and shape loads (in place)."""
    Rx = skew(R_hat)
    JR = J.v @ R_hat
    K[0:3, 0:3] -= 3 * n2_gg * (-skew(JR) @ Rx + Rx @ J.v @ Rx)
    K[0:3, 3:] -= 3 * n2_gg * (Rx @ (J.d @ R_hat).T)
    tr_dd = np.trace(J.dd, axis1=2, axis2=3)
    K[3:, 3:] += 0.5 * n2_gg * (3 * np.einsum("a,jlab,b->jl", R_hat, J.dd, R_hat) - tr_dd)
    K[3:, 0:3] += 3 * n2_gg * (J.d @ R_hat) @ Rx


def sc_point(sc: Spacecraft, part: PlantPart) -> np.ndarray:
    """Interface point of ``part`` from the bus CoM (bus axes)."""
    return part.spec.point - sc.bus.com_offset
