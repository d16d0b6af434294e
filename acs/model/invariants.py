"""Modal invariants of an appendage (docs/dynamics.md §2): computed once, vectorised over nodes.

For nodes ``i`` with mass ``m_i``, position ``r_i`` and mode-shape rows ``A_i`` (3 x n),
with ``d_i = r_i + A_i q`` the deformed position (appendage frame):

========  =========  ===================================================================
name      shape      definition
========  =========  ===================================================================
mass      ()         ``sum m_i``
S0        (3,)       ``sum m_i r_i`` (first moment about the interface point)
I0        (3, 3)     ``sum m_i K(r_i, r_i) + sum j_i`` (inertia about the interface point)
P_t       (3, n)     ``sum m_i A_i``  (translational participation)
P_r       (3, n)     ``sum m_i r_i x A_i + sum j_i Phi_i`` (rotational participation)
M_q       (n, n)     ``sum m_i A_i^T A_i + sum Phi_i^T j_i Phi_i`` (modal mass)
I1        (n, 3, 3)  ``dI/dq_k = sum m_i (2 r.a I - r a^T - a r^T)``, ``a = A_i e_k``
I2        (n, n,3,3) ``I(q) = I0 + q_k I1_k + q_k q_l I2_kl``
H1        (n, 3, n)  ``H(q) = P_r + q_k H1_k``, ``H1_k = sum m_i [a_ik x] A_i``
========  =========  ===================================================================

so that the appendage inertia about its interface is ``I(q)``, its first moment
``S(q) = S0 + P_t q`` and the angular-momentum coupling of the modal rates ``H(q) qdot``.
``K(a, b) = (a.b) I - b a^T`` (dynamics.md §2). Nodal rotary inertia ``j_i`` (with rotation shapes
``Phi_i``) enters to first order: it does not rotate with the elastic deformation, so it adds
to ``I0``, ``P_r`` and ``M_q`` only.

From an interface (effective-mass) description the second-order invariants ``I1, I2, H1``
are unknown; they are set to ``None`` and the nonlinear model then drops the
dependence of the appendage inertia on the modal coordinates (``ModalInvariants.complete``
is ``False`` and the plant says so).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from acs.errors import ModelError
from acs.memo import Memo
from acs.model.spec import FloatArray, InterfaceModes, NodalModes


@dataclass(frozen=True, kw_only=True)
class ModalInvariants:
    """Modal invariants of one appendage (see module docstring for definitions)."""

    mass: float
    S0: FloatArray
    I0: FloatArray
    P_t: FloatArray
    P_r: FloatArray
    M_q: FloatArray
    Omega: FloatArray
    zeta: FloatArray
    I1: FloatArray | None = None
    I2: FloatArray | None = None
    H1: FloatArray | None = None

    @property
    def n_modes(self) -> int:
        return int(self.Omega.size)

    @property
    def complete(self) -> bool:
        """True when the second-order invariants (q-dependent inertia) are known."""
        return self.I1 is not None

    @property
    def K_q(self) -> FloatArray:
        """Modal stiffness ``M_q diag(Omega^2)`` (docs/dynamics.md §2)."""
        return self.M_q * (self.Omega**2)[None, :]

    @property
    def C_q(self) -> FloatArray:
        """Modal damping ``M_q diag(2 zeta Omega)`` (docs/dynamics.md §2)."""
        return self.M_q * (2.0 * self.zeta * self.Omega)[None, :]

    def select(self, keep: np.ndarray) -> ModalInvariants:
        """Invariants of the same appendage keeping only modes ``keep`` (exact: the
        invariants of a mode subset are the sub-blocks)."""
        k = np.asarray(keep, dtype=np.int64)
        return ModalInvariants(
            mass=self.mass,
            S0=self.S0,
            I0=self.I0,
            P_t=self.P_t[:, k],
            P_r=self.P_r[:, k],
            M_q=self.M_q[np.ix_(k, k)],
            Omega=self.Omega[k],
            zeta=self.zeta[k],
            I1=None if self.I1 is None else self.I1[k],
            I2=None if self.I2 is None else self.I2[np.ix_(k, k)],
            H1=None if self.H1 is None else self.H1[k][:, :, k],
        )

    def effective_mass(self) -> tuple[FloatArray, FloatArray]:
        """Modal effective masses about the interface, per direction.

        Returns
        -------
        m_eff_t : (3, n) kg — ``P_t[d, k]^2 / M_q[k, k]``
        m_eff_r : (3, n) kg m^2 — ``P_r[d, k]^2 / M_q[k, k]``
        """
        mk = np.diag(self.M_q)
        return self.P_t**2 / mk, self.P_r**2 / mk


def _cross_cols(r: FloatArray, A: FloatArray) -> FloatArray:
    """``r_i x A_i[:, k]`` for all nodes and modes: r (N, 3), A (N, 3, n) -> (N, 3, n)."""
    rx, ry, rz = (r[:, c, None] for c in range(3))
    ax, ay, az = A[:, 0, :], A[:, 1, :], A[:, 2, :]
    return np.stack((ry * az - rz * ay, rz * ax - rx * az, rx * ay - ry * ax), axis=1)


def invariants_from_nodal(modes: NodalModes, *, second_order: bool = True) -> ModalInvariants:
    """Compute the modal invariants from nodal data in O(N n^2), no loop over nodes.

    Parameters
    ----------
    modes
        Nodal modal data (appendage frame).
    second_order
        Also compute ``I1, I2, H1`` (needed by the nonlinear model).
    """
    m, r, A = modes.m, modes.r, modes.phi_t
    n = A.shape[2]
    mass = float(m.sum())
    S0 = m @ r
    rr = np.einsum("i,ia,ib->ab", m, r, r, optimize=True)
    I0 = np.trace(rr) * np.eye(3) - rr
    P_t = np.einsum("i,iak->ak", m, A, optimize=True)
    P_r = np.einsum("i,iak->ak", m, _cross_cols(r, A), optimize=True)
    sw = np.sqrt(m)[:, None]
    # Y[a, b] = sum_i m_i A_i[a, :]^T A_i[b, :]  (n x n each) — nine BLAS products.
    Aw = [A[:, a, :] * sw for a in range(3)]
    Y = np.empty((3, 3, n, n))
    for a in range(3):
        for b in range(a, 3):
            Y[a, b] = Aw[a].T @ Aw[b]
            Y[b, a] = Y[a, b].T
    M_q = Y[0, 0] + Y[1, 1] + Y[2, 2]  # copy: rotary terms are added below
    if modes.j is not None:
        I0 = I0 + modes.j.sum(axis=0)
        if modes.phi_r is not None:
            jPhi = modes.j @ modes.phi_r  # (N, 3, n): batched, then plain BLAS products
            P_r = P_r + jPhi.sum(axis=0)
            n_r = modes.phi_r.shape[0] * 3
            M_q = M_q + modes.phi_r.reshape(n_r, n).T @ jPhi.reshape(n_r, n)
    I1 = I2 = H1 = None
    if second_order:
        X = np.einsum("i,ia,ibk->kab", m, r, A, optimize=True)  # sum m r_a A_bk
        trX = np.trace(X, axis1=1, axis2=2)
        I1 = 2.0 * trX[:, None, None] * np.eye(3) - X - np.transpose(X, (0, 2, 1))
        # I2[k, l] = (a_k . a_l) I - (a_l a_k^T + a_k a_l^T)/2, summed with masses.
        Ykl = np.transpose(Y, (2, 3, 0, 1))  # [k, l, a, b] = sum m A_ak A_bl
        dot_kl = Y[0, 0] + Y[1, 1] + Y[2, 2]  # sum m a_k . a_l (translations only)
        I2 = dot_kl[:, :, None, None] * np.eye(3) - 0.5 * (Ykl + np.transpose(Ykl, (1, 0, 2, 3)))
        # H1[k, :, l] = sum m a_k x a_l
        H1 = np.empty((n, 3, n))
        H1[:, 0, :] = Y[1, 2] - Y[2, 1]
        H1[:, 1, :] = Y[2, 0] - Y[0, 2]
        H1[:, 2, :] = Y[0, 1] - Y[1, 0]
    return ModalInvariants(
        mass=mass,
        S0=S0,
        I0=I0,
        P_t=P_t,
        P_r=P_r,
        M_q=M_q,
        Omega=modes.Omega.copy(),
        zeta=modes.zeta.copy(),
        I1=I1,
        I2=I2,
        H1=H1,
    )


def invariants_from_interface(data: InterfaceModes) -> ModalInvariants:
    """Map an interface (effective-mass) description onto the invariants (first order)."""
    return ModalInvariants(
        mass=data.mass,
        S0=data.S0,
        I0=data.I0,
        P_t=data.P_t,
        P_r=data.P_r,
        M_q=data.M_q,
        Omega=data.Omega,
        zeta=data.zeta,
    )


def invariants(data: NodalModes | InterfaceModes) -> ModalInvariants:
    """Invariants of either kind of modal data."""
    if isinstance(data, NodalModes):
        return invariants_from_nodal(data)
    return invariants_from_interface(data)


def check_mass_orthogonal(inv: ModalInvariants, *, rtol: float = 1e-6) -> None:
    """Raise :class:`ModelError` naming the worst pair if ``M_q`` is not diagonal.

    The modal equations ``M_q (q'' + D q' + Omega q)`` assume mass-orthogonal modes.
    """
    Mq = inv.M_q
    d = np.sqrt(np.abs(np.diag(Mq)))
    if np.any(d == 0.0):
        k = int(np.argmin(d))
        raise ModelError(f"mode {k + 1} has zero modal mass (all-zero mode shape?)")
    rel = np.abs(Mq) / np.outer(d, d)
    np.fill_diagonal(rel, 0.0)
    if rel.size and rel.max() > rtol:
        i, j = np.unravel_index(int(np.argmax(rel)), rel.shape)
        raise ModelError(
            f"modes are not mass-orthogonal: modes {i + 1} and {j + 1} have normalised "
            f"cross modal mass {rel[i, j]:.3g} (tolerance {rtol:g}); give generalised masses "
            "or re-export mass-normalised modes"
        )


#: checked invariants per modal data object (its owner: modal data are frozen, so the
#: object's identity stands for its content): one computation however many plants,
#: truncations and mode tables a command builds from it
_INVARIANTS: Memo[ModalInvariants] = Memo("model.invariants", maxsize=32)


def checked_invariants(data: NodalModes | InterfaceModes, name: str) -> ModalInvariants:
    """:func:`invariants` of ``data``, checked mass-orthogonal (errors name the appendage
    ``name``), computed once per data object (:mod:`acs.memo`)."""

    def make() -> ModalInvariants:
        full = invariants(data)
        try:
            check_mass_orthogonal(full)
        except ModelError as exc:  # re-raise with the appendage's name
            raise ModelError(f"appendage {name!r}: {exc}") from None
        return full

    return _INVARIANTS.get("checked", make, owner=data)
