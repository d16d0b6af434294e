"""The MPC quadratic programme: built once, only its vectors change per step.

Prediction model (:mod:`acs.design.synthesis_model`, delay-augmented state
``xi = (x, u_prev)``): the decision variables are the feedback parts ``du_i = u_i - u_ff``
of the commands over the horizon ``i = 0 .. N-1``, with the feedforward
``u_ff = J alpha_ref`` (clipped to the torque bounds) and the reference acceleration held
over the horizon::

    xi_{i+1} = Phi xi_i + G du_i + Gw alpha,        Gw = G J + Ga

Cost ``sum_{i<N} (xi_i' Q xi_i + du_i' R du_i) + xi_N' P xi_N`` with ``P`` the DARE solution
of ``(Phi, G, Q, R)``, so the unconstrained optimum is the LQR law exactly (principle of
optimality). Constraints:

* hard torque bounds ``|u_ff + du_i| <= T_max`` per axis (a box on ``du``);
* optional rate bounds on the absolute body rate ``|omega_err + omega_ref| <= omega_max``
  at ``i = 1..N`` (``omega_ref`` held), and wheel-momentum bounds ``|h_i| <= h_max`` with
  ``h_{i} = h_0 - dt sum_{j<i} u_j`` (body torque is the negative wheel-momentum rate);
* these state bounds are *soft* by default: one non-negative slack per bounded signal and
  axis, shared over the horizon, with a linear plus a quadratic penalty, so the QP is
  always feasible; ``soft=False`` makes them hard (and the QP may be infeasible). The
  penalties are moderate (1 and 100 on the normalised cost by default): the linear term is
  an exact penalty only while the bound's multiplier stays below it, but large penalties
  make OSQP's dual variables large and cost it thousands of iterations (measured: 3700
  iterations with 1e4, 100 with 1, the hard bound 75).

Two formulations (strategy classes with the same interface, chosen by the benchmark
``tests/benchmarks/bench_mpc.py``):

* :class:`CondensedQp`: the states are eliminated, ``X = Sx xi0 + Su U + Sw alpha``; only
  ``N n_u`` inputs (+ slacks) are variables; the Hessian is dense but small, and its size
  does not grow with the number of modes. Per step: ``q = Fx xi0 + Fa alpha``.
* :class:`SparseQp`: states and inputs are variables, the dynamics are equality
  constraints; the KKT system is sparse but grows with ``N n_x``.

The cost is normalised so OSQP's absolute tolerances act on O(1) numbers: by the largest
Hessian diagonal (condensed; the condensed Hessian is then well conditioned, cond ~2 for the
seed satellite) or by the input weight (sparse: the terminal weight would otherwise make the
state part vanish against the tolerances and stop the solver early on a wrong answer).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from acs.design.errors import DesignError

FloatArray = NDArray[np.float64]

__all__ = ["CondensedQp", "MpcModel", "QpFormulation", "QpVectors", "SparseQp", "StateBounds"]

INF = np.inf


class QpFormulation(enum.Enum):
    CONDENSED = "condensed"
    SPARSE = "sparse"


@dataclass(frozen=True, kw_only=True)
class StateBounds:
    """Optional bounds on the absolute rate (rad/s) and wheel momentum (N m s), per axis."""

    rate_max: tuple[float, float, float] | None = None
    momentum_max: tuple[float, float, float] | None = None
    soft: bool = True

    def __post_init__(self) -> None:
        for name in ("rate_max", "momentum_max"):
            v = getattr(self, name)
            if v is not None and (len(v) != 3 or not all(np.isfinite(x) and x > 0 for x in v)):
                raise DesignError(f"MPC {name} must be 3 numbers > 0, got {v}")


@dataclass(frozen=True, kw_only=True)
class MpcModel:
    """The prediction model, weights and bounds the QP is built from.

    ``Phi`` (na, na), ``G`` (na, 3) and ``Gw = G J + Ga`` (na, 3) are the delay-augmented
    sampled dynamics ``xi+ = Phi xi + G du + Gw alpha``; ``Q``, ``R`` the stage weights,
    ``P`` the terminal weight (the DARE solution); ``C_omega`` (3, na) picks the rate error;
    ``horizon`` is ``N`` (samples), ``dt`` the sample period (s), ``torque_max`` (3,) the
    hard torque bounds (N m), ``bounds`` the optional rate/momentum bounds and
    ``slack_weight``, ``slack_quadratic`` their penalties on the normalised cost.

    Raises
    ------
    DesignError
        ``horizon`` is not an integer >= 1.
    """

    Phi: FloatArray  # (na, na)
    G: FloatArray  # (na, 3)
    Gw: FloatArray  # (na, 3): effect of alpha_ref incl. feedforward
    Q: FloatArray
    R: FloatArray
    P: FloatArray
    C_omega: FloatArray  # (3, na)
    horizon: int
    dt: float
    torque_max: FloatArray  # (3,)
    bounds: StateBounds
    slack_weight: float = 1.0  # linear penalty, relative to the normalised cost
    slack_quadratic: float = 1e2

    @property
    def na(self) -> int:
        return self.Phi.shape[0]

    @property
    def nu(self) -> int:
        return self.G.shape[1]

    def __post_init__(self) -> None:
        if not isinstance(self.horizon, int) or self.horizon <= 0:
            raise DesignError(f"MPC horizon must be an integer >= 1, got {self.horizon!r}")


@dataclass(frozen=True, kw_only=True)
class QpVectors:
    q: FloatArray
    l: FloatArray
    u: FloatArray


def _prediction(m: MpcModel) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``Sx (N na, na)``, ``Su (N na, N nu)``, ``Sw (N na, 3)`` for ``xi_1..xi_N``."""
    N, na, nu = m.horizon, m.na, m.nu
    Sx = np.zeros((N * na, na))
    Su = np.zeros((N * na, N * nu))
    Sw = np.zeros((N * na, 3))
    P_i = np.eye(na)
    acc_w = np.zeros((na, 3))
    PG = []  # Phi^k G
    for i in range(N):
        PG.append(P_i @ m.G)
        acc_w = acc_w + P_i @ m.Gw
        P_i = m.Phi @ P_i
        Sx[i * na : (i + 1) * na] = P_i
        Sw[i * na : (i + 1) * na] = acc_w
    for i in range(N):
        for j in range(i + 1):
            Su[i * na : (i + 1) * na, j * nu : (j + 1) * nu] = PG[i - j]
    return Sx, Su, Sw


class _Common:
    """Constraint rows on the inputs and slacks shared by both formulations."""

    model: MpcModel
    n_slack: int
    scale: float

    def _slack_layout(self) -> tuple[bool, bool]:
        b = self.model.bounds
        return b.rate_max is not None, b.momentum_max is not None

    def _momentum_rows(self) -> FloatArray:
        """``(3N, N nu)``: ``h_i - h_0 = -dt sum_{j<i} du_j`` (+ feedforward part)."""
        N, dt = self.model.horizon, self.model.dt
        L = np.tril(np.ones((N, N)))
        return np.asarray(-dt * np.kron(L, np.eye(3)), dtype=float)

    def _momentum_band(self, u_ff: FloatArray, h0: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(lo, hi)`` of ``h_i - h_0`` rows: ``|h_0 - i dt u_ff + (rows) du| <= h_max``."""
        m = self.model
        N = m.horizon
        k = np.repeat(np.arange(1, N + 1), 3)
        o = np.tile(h0, N) - m.dt * k * np.tile(u_ff, N)
        hmax = np.tile(np.asarray(m.bounds.momentum_max), N)
        return -hmax - o, hmax - o

    def box(self, u_ff: FloatArray) -> tuple[FloatArray, FloatArray]:
        N = self.model.horizon
        T = self.model.torque_max
        return np.tile(-T - u_ff, N), np.tile(T - u_ff, N)


class CondensedQp(_Common):
    """The condensed QP: the states are eliminated, ``X = Sx xi0 + Su U + Sw alpha``.

    The variables are the ``N`` input corrections ``du_i`` (then the slacks); the Hessian
    ``P`` (upper triangle) and the constraint matrix ``A`` are fixed, and per step only
    ``q = Fx xi0 + Fa alpha`` and the bounds change. The cost is divided by the largest
    diagonal entry of the condensed Hessian (:attr:`scale`).
    """

    formulation = QpFormulation.CONDENSED

    def __init__(self, model: MpcModel) -> None:
        self.model = m = model
        N, na, nu = m.horizon, m.na, m.nu
        Sx, Su, Sw = _prediction(m)
        Qbar_Su = np.empty_like(Su)
        for i in range(N):
            W = m.P if i == N - 1 else m.Q
            Qbar_Su[i * na : (i + 1) * na] = W @ Su[i * na : (i + 1) * na]
        H = Su.T @ Qbar_Su + np.kron(np.eye(N), m.R)
        H = 0.5 * (H + H.T)
        self.H = H
        self.scale = float(np.max(np.diag(H)))
        self.Fx = 2.0 * Qbar_Su.T @ Sx / self.scale  # q = Fx xi0 + Fa alpha
        self.Fa = 2.0 * Qbar_Su.T @ Sw / self.scale
        has_rate, has_mom = self._slack_layout()
        soft = m.bounds.soft
        n_s = 3 * (int(has_rate) + int(has_mom)) if soft else 0
        self.n_slack = n_s
        nU = N * nu
        self.n_var = nU + n_s
        Pq = np.zeros((self.n_var, self.n_var))
        Pq[:nU, :nU] = 2.0 * H / self.scale
        if n_s:
            Pq[nU:, nU:] = m.slack_quadratic * np.eye(n_s)
        self.q_slack = np.full(n_s, m.slack_weight)
        rows = [np.hstack([np.eye(nU), np.zeros((nU, n_s))])]
        self._blocks: list[tuple[str, int]] = [("box", nU)]
        s_col = 0
        if has_rate:
            Cw = np.kron(np.eye(N), m.C_omega)
            self.Ar = Cw @ Su
            self.Rx = Cw @ Sx
            self.Ra = Cw @ Sw
            rows += self._soft_rows(self.Ar, s_col, n_s, soft, "rate")
            s_col += 3 if soft else 0
        if has_mom:
            self.Am = self._momentum_rows()
            rows += self._soft_rows(self.Am, s_col, n_s, soft, "momentum")
        if n_s:
            rows.append(np.hstack([np.zeros((n_s, nU)), np.eye(n_s)]))
            self._blocks.append(("slack", n_s))
        self.P = sp.triu(sp.csc_matrix(Pq), format="csc")
        self.A = sp.csc_matrix(np.vstack(rows))

    def _soft_rows(
        self, Arow: FloatArray, s_col: int, n_s: int, soft: bool, name: str
    ) -> list[FloatArray]:
        nrow = Arow.shape[0]
        if not soft:
            self._blocks.append((name, nrow))
            return [Arow]
        E = np.zeros((nrow, n_s))
        E[:, s_col : s_col + 3] = np.tile(np.eye(3), (nrow // 3, 1))
        self._blocks += [(name + "_upper", nrow), (name + "_lower", nrow)]
        return [np.hstack([Arow, -E]), np.hstack([Arow, E])]

    def vectors(
        self,
        xi0: FloatArray,
        alpha: FloatArray,
        u_ff: FloatArray,
        omega_ref: FloatArray,
        h0: FloatArray,
    ) -> QpVectors:
        """``q, l, u`` for the state ``xi0``, the reference acceleration ``alpha`` and rate
        ``omega_ref``, the feedforward torque ``u_ff`` and the wheel momentum ``h0``.

        ``q = (Fx xi0 + Fa alpha, slack weights)``; ``l, u`` from :meth:`bounds`.
        """
        q = np.concatenate([self.Fx @ xi0 + self.Fa @ alpha, self.q_slack])
        lo, hi = self.bounds(xi0, alpha, u_ff, omega_ref, h0)
        return QpVectors(q=q, l=lo, u=hi)

    def bounds_depend_on_state(self) -> bool:
        """Whether ``l, u`` move with ``xi0`` and ``alpha`` (rate bounds), besides ``u_ff``
        (torque box), ``omega_ref`` (rate) and ``h0`` (momentum)."""
        return any(name.startswith("rate") for name, _ in self._blocks)

    def bounds(
        self,
        xi0: FloatArray,
        alpha: FloatArray,
        u_ff: FloatArray,
        omega_ref: FloatArray,
        h0: FloatArray,
    ) -> tuple[FloatArray, FloatArray]:
        """``l, u`` of the constraint rows, block by block: the torque box on ``du``, the
        rate bounds (moving with ``xi0``, ``alpha`` and ``omega_ref``), the momentum bounds
        (moving with ``u_ff`` and ``h0``), each as upper/lower rows with a slack when soft,
        then ``slack >= 0``."""
        m = self.model
        N = m.horizon
        lb, ub = [], []
        for name, nrow in self._blocks:
            if name == "box":
                lo, hi = self.box(u_ff)
            elif name.startswith("rate"):
                o = self.Rx @ xi0 + self.Ra @ alpha + np.tile(omega_ref, N)
                wmax = np.tile(np.asarray(m.bounds.rate_max), N)
                lo, hi = _sided(name, -wmax - o, wmax - o)
            elif name.startswith("momentum"):
                lo, hi = _sided(name, *self._momentum_band(u_ff, h0))
            else:  # slack >= 0
                lo, hi = np.zeros(nrow), np.full(nrow, INF)
            lb.append(lo)
            ub.append(hi)
        return np.concatenate(lb), np.concatenate(ub)

    def first_input(self, z: FloatArray) -> FloatArray:
        return np.asarray(z[0 : self.model.nu])

    def slacks(self, z: FloatArray) -> FloatArray:
        return np.asarray(z[self.n_var - self.n_slack :])

    def shifted(self, z: FloatArray) -> FloatArray:
        nu, N = self.model.nu, self.model.horizon
        out = np.array(z, dtype=float)
        out[0 : (N - 1) * nu] = z[nu : N * nu]
        return out

    def explicit_gain(self) -> tuple[FloatArray, FloatArray]:
        """``(K, K_alpha)``: the unconstrained ``du_0 = -K xi0 - K_alpha alpha``."""
        nu = self.model.nu
        Pinv = np.linalg.inv(2.0 * self.H / self.scale)
        return (Pinv @ self.Fx)[:nu], (Pinv @ self.Fa)[:nu]


def _sided(name: str, lo: FloatArray, hi: FloatArray) -> tuple[FloatArray, FloatArray]:
    if name.endswith("_upper"):
        return np.full(lo.shape, -INF), hi
    if name.endswith("_lower"):
        return lo, np.full(hi.shape, INF)
    return lo, hi


class SparseQp(_Common):
    """The sparse QP: states and inputs are variables, the dynamics equality constraints.

    ``q`` is fixed (zero but for the slack weights); per step only the bounds change (the
    first dynamics rows carry ``Phi xi0``). The cost is divided by the largest input
    weight (:attr:`scale`).

    The state variables are scaled, ``xi = D xi~`` with ``D = diag(P)^(-1/2)``, so that
    all cost terms are O(1) (measured: 275 -> fewer OSQP iterations per warm-started step).
    """

    formulation = QpFormulation.SPARSE

    def __init__(self, model: MpcModel) -> None:
        self.model = m = model
        N, na, nu = m.horizon, m.na, m.nu
        nX, nU = N * na, N * nu
        has_rate, has_mom = self._slack_layout()
        soft = m.bounds.soft
        n_s = 3 * (int(has_rate) + int(has_mom)) if soft else 0
        self.n_slack = n_s
        self.n_var = nX + nU + n_s
        # State scaling xi = D xi~ with D = diag(P)^-1/2: the terminal weight becomes O(1).
        pd = np.diag(m.P)
        d = np.where(pd > 0, 1.0 / np.sqrt(np.where(pd > 0, pd, 1.0)), 1.0)
        self.d = d
        Dm = np.diag(d)
        Phi_s = (m.Phi * d[None, :]) / d[:, None]  # D^-1 Phi D
        G_s = m.G / d[:, None]
        self._Phi_s_xi0 = m.Phi / d[:, None]  # D^-1 Phi (acts on the unscaled xi0)
        self._Gw_s = m.Gw / d[:, None]
        Qs_ = Dm @ m.Q @ Dm
        Ps_ = Dm @ m.P @ Dm
        Qs = [sp.csc_matrix(Qs_)] * (N - 1) + [sp.csc_matrix(Ps_)]
        H = sp.block_diag(Qs + [sp.kron(sp.eye(N), sp.csc_matrix(m.R))], format="csc")
        self.scale = float(np.max(np.diag(m.R)))
        blocks = [2.0 * H / self.scale]
        if n_s:
            blocks.append(m.slack_quadratic * sp.eye(n_s))
        self.P = sp.triu(sp.block_diag(blocks, format="csc"), format="csc")
        self.q_slack = np.full(n_s, m.slack_weight)
        self.nX, self.nU = nX, nU
        # Dynamics: xi_{i+1} - Phi xi_i - G du_i = Gw alpha (+ Phi xi0 for i = 0).
        Ax = sp.eye(nX) - sp.kron(sp.eye(N, k=-1), sp.csc_matrix(Phi_s))
        Bu = -sp.kron(sp.eye(N), sp.csc_matrix(G_s))
        Z = sp.csc_matrix((nX, n_s))
        rows = [sp.hstack([Ax, Bu, Z])]
        self._blocks: list[tuple[str, int]] = [("dyn", nX)]
        rows.append(sp.hstack([sp.csc_matrix((nU, nX)), sp.eye(nU), sp.csc_matrix((nU, n_s))]))
        self._blocks.append(("box", nU))
        s_col = 0
        if has_rate:
            Cw = sp.kron(sp.eye(N), sp.csc_matrix(m.C_omega * d[None, :]))
            Arow = sp.hstack([Cw, sp.csc_matrix((3 * N, nU))])
            rows += self._rows(Arow, s_col, n_s, soft, "rate")
            s_col += 3 if soft else 0
        if has_mom:
            Arow = sp.hstack([sp.csc_matrix((3 * N, nX)), sp.csc_matrix(self._momentum_rows())])
            rows += self._rows(Arow, s_col, n_s, soft, "momentum")
        if n_s:
            rows.append(sp.hstack([sp.csc_matrix((n_s, nX + nU)), sp.eye(n_s)]))
            self._blocks.append(("slack", n_s))
        self.A = sp.vstack(rows, format="csc")

    def _rows(self, Arow: sp.spmatrix, s_col: int, n_s: int, soft: bool, name: str) -> list:
        nrow = Arow.shape[0]
        if not soft:
            self._blocks.append((name, nrow))
            return [sp.hstack([Arow, sp.csc_matrix((nrow, n_s))])]
        E = np.zeros((nrow, n_s))
        E[:, s_col : s_col + 3] = np.tile(np.eye(3), (nrow // 3, 1))
        self._blocks += [(name + "_upper", nrow), (name + "_lower", nrow)]
        return [sp.hstack([Arow, sp.csc_matrix(-E)]), sp.hstack([Arow, sp.csc_matrix(E)])]

    def vectors(
        self,
        xi0: FloatArray,
        alpha: FloatArray,
        u_ff: FloatArray,
        omega_ref: FloatArray,
        h0: FloatArray,
    ) -> QpVectors:
        q = np.concatenate([np.zeros(self.nX + self.nU), self.q_slack])
        lo, hi = self.bounds(xi0, alpha, u_ff, omega_ref, h0)
        return QpVectors(q=q, l=lo, u=hi)

    def bounds_depend_on_state(self) -> bool:
        """``l, u`` always move with ``xi0`` (the first dynamics rows); ``q`` never does."""
        return True

    def bounds(
        self,
        xi0: FloatArray,
        alpha: FloatArray,
        u_ff: FloatArray,
        omega_ref: FloatArray,
        h0: FloatArray,
    ) -> tuple[FloatArray, FloatArray]:
        """``l, u`` of the constraint rows, block by block: the dynamics equalities
        (``l = u``: ``Gw alpha`` at every step plus ``Phi xi0`` at the first, scaled), the
        torque box on ``du``, the rate and momentum bounds (upper/lower rows with a slack
        when soft), then ``slack >= 0``."""
        m = self.model
        N = m.horizon
        lb, ub = [], []
        for name, nrow in self._blocks:
            if name == "dyn":
                w = np.tile(self._Gw_s @ alpha, N)
                w[: m.na] += self._Phi_s_xi0 @ xi0
                lo = hi = w
            elif name == "box":
                lo, hi = self.box(u_ff)
            elif name.startswith("rate"):
                o = np.tile(omega_ref, N)
                wmax = np.tile(np.asarray(m.bounds.rate_max), N)
                lo, hi = _sided(name, -wmax - o, wmax - o)
            elif name.startswith("momentum"):
                lo, hi = _sided(name, *self._momentum_band(u_ff, h0))
            else:
                lo, hi = np.zeros(nrow), np.full(nrow, INF)
            lb.append(lo)
            ub.append(hi)
        return np.concatenate(lb), np.concatenate(ub)

    def first_input(self, z: FloatArray) -> FloatArray:
        return np.asarray(z[self.nX : self.nX + self.model.nu])

    def slacks(self, z: FloatArray) -> FloatArray:
        return np.asarray(z[self.n_var - self.n_slack :])

    def shifted(self, z: FloatArray) -> FloatArray:
        m = self.model
        na, nu, N = m.na, m.nu, m.horizon
        out = np.array(z, dtype=float)
        out[0 : (N - 1) * na] = z[na : N * na]
        u0 = self.nX
        out[u0 : u0 + (N - 1) * nu] = z[u0 + nu : u0 + N * nu]
        return out


def build_qp(model: MpcModel, formulation: QpFormulation) -> CondensedQp | SparseQp:
    """The QP of ``formulation`` for ``model``."""
    if formulation is QpFormulation.CONDENSED:
        return CondensedQp(model)
    return SparseQp(model)
