"""Exponential time-differencing Runge–Kutta integrators (ETDRK4, ETD2RK) for the flexible
plant: the one ETD module (open-loop simulation, :mod:`acs.sim.open_loop`; the closed-loop
interval integrator, :mod:`acs.sim.integrator`).

Why not a general-purpose ODE solver: the stiffness of a flexible spacecraft is the linear
modal stiffness (cantilever modes up to 100+ Hz), while the nonlinear terms (gyroscopic,
centrifugal, large rotations) are slow. ETDRK4 (Cox & Matthews, J. Comput. Phys. 176, 2002)
writes ``x' = L x + N(x)`` with ``L`` the Jacobian at a recent state and ``N = f - L x``; the
linear part is propagated exactly by matrix exponentials, so high modes are neither damped
numerically nor limit the step; ``N`` is treated to 4th order (ETD2RK: 2nd order, two RHS
evaluations per step instead of four). ``L`` is refreshed when the hinge angles or body
rates move away from where it was taken (the step stays 4th order for any fixed ``L``;
refreshing keeps ``N`` non-stiff).

A step is one casadi ``Function`` (:func:`etd_step`, :func:`etd2_step`) with the exponential
matrices as *inputs* (:func:`etd_constants`, :func:`etd2_constants`): relinearising costs a
Jacobian and the phi-functions (:func:`phi_functions_fast`, milliseconds), no rebuild of the
graph. :class:`ETDRK4` runs blocks of steps with constant input (open loop); the closed-loop
engine maps the same step over a controller interval.

The phi-functions come from balancing, Taylor series and doubling
(:func:`phi_functions_fast`), checked against the matrix exponential of the augmented block
matrix (:func:`phi_functions`); the propagator ``e^{hL}`` itself from scipy's ``expm``.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.linalg as sla

FloatArray = np.ndarray

ETDRK4_MATRICES = ("E2", "Q", "G1", "F1", "F2", "F3", "G2", "G3")  # ETDRK4 (etd_step)
ETD2RK_MATRICES = ("L", "P1", "P2")  # ETD2RK: L, h phi1(hL), h phi2(hL)


def phi_functions(Z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``e^Z, phi1(Z), phi2(Z), phi3(Z)`` with ``phi_k(z) = (e^z - sum_{j<k} z^j/j!)/z^k``.

    Reference implementation: one matrix exponential of the augmented block matrix (slow:
    (4n)^3; used to test :func:`phi_functions_fast`).
    """
    n = Z.shape[0]
    W = np.zeros((4 * n, 4 * n))
    W[:n, :n] = Z
    eye = np.eye(n)
    W[:n, n : 2 * n] = eye
    W[n : 2 * n, 2 * n : 3 * n] = eye
    W[2 * n : 3 * n, 3 * n :] = eye
    E = sla.expm(W)
    return E[:n, :n], E[:n, n : 2 * n], E[:n, 2 * n : 3 * n], E[:n, 3 * n :]


def _balance(Z: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Diagonal similarity ``D^-1 Z D`` with powers of 2 reducing the 1-norm (Parlett–Reinsch)."""
    B, (scale, _) = sla.matrix_balance(Z, permute=False, separate=True)
    return B, scale


def phi_functions_fast(Z: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """``e^Z, phi1(Z), phi2(Z), phi3(Z)`` by balancing, Taylor series and squaring.

    ``phi_k(Z) = sum_j Z^j / (j + k)!``. The balanced matrix is scaled by ``2^-s`` to 1-norm
    <= 1/4, where a degree-14 Taylor polynomial of ``phi_3`` is accurate to round-off, then
    ``phi_2, phi_1, e`` follow from ``phi_{k} = I/k! + Z phi_{k+1}`` and the doubling formula
    ``phi_k(2Z) = 2^-k (e^Z phi_k(Z) + sum_{j=1..k} phi_j(Z) / (k-j)!)`` (Skaflestad & Wright,
    Appl. Numer. Math. 59, 2009) undoes the scaling: ~4 matrix products per doubling.
    """
    n = Z.shape[0]
    B, d = _balance(np.asarray(Z, dtype=float))
    norm = float(np.max(np.sum(np.abs(B), axis=0))) if n else 0.0
    s = max(0, int(np.ceil(np.log2(norm / 0.25)))) if norm > 0.25 else 0
    A = B / 2.0**s
    eye = np.eye(n)
    fact = [1.0]
    for j in range(1, 20):
        fact.append(fact[-1] * j)
    m = 14
    P3 = eye / fact[m + 3]
    for j in range(m - 1, -1, -1):
        P3 = eye / fact[j + 3] + A @ P3
    P2 = eye / 2.0 + A @ P3
    P1 = eye + A @ P2
    E = eye + A @ P1
    for _ in range(s):
        E_old, P1_old, P2_old = E, P1, P2
        P3 = (E_old @ P3 + P1_old / 2.0 + P2_old + P3) / 8.0
        P2 = (E_old @ P2_old + P1_old + P2_old) / 4.0
        P1 = (E_old @ P1_old + P1_old) / 2.0
        E = E_old @ E_old
    Dl = d[:, None]
    Dr = 1.0 / d[None, :]
    return E * Dl * Dr, P1 * Dl * Dr, P2 * Dl * Dr, P3 * Dl * Dr


def etd_constants(L: FloatArray, h: float) -> dict[str, FloatArray]:
    """The ETDRK4 matrices for step ``h`` and linear part ``L``."""
    _, P1, P2, P3 = phi_functions_fast(h * L)
    E2, Q1, _, _ = phi_functions_fast(0.5 * h * L)
    # The propagator multiplies the state every step: from scipy's expm, since the ~1e-13
    # spectral error of the doubled exponential accumulates into an energy drift (2e-9 over
    # 200 s on the seed satellite, tests/model/test_conservation.py); the half-step
    # exponential and the phi-functions only feed the stages of the small nonlinear
    # remainder, so their doubling error is harmless.
    E = sla.expm(h * L)
    F1 = h * (P1 - 3 * P2 + 4 * P3)
    F2 = h * (2 * P2 - 4 * P3)
    F3 = h * (4 * P3 - P2)
    return {
        "E2": E2,
        "Q": 0.5 * h * Q1,
        "G1": E - F1 @ L,
        "F1": F1,
        "F2": F2,
        "F3": F3,
        "G2": F2 @ L,
        "G3": F3 @ L,
    }


def etd2_constants(L: FloatArray, h: float) -> dict[str, FloatArray]:
    """The ETD2RK matrices for step ``h``."""
    _, P1, P2, _ = phi_functions_fast(h * L)
    return {"L": L, "P1": h * P1, "P2": h * P2}


def etd2_step(f: ca.Function, nx: int, nw: int) -> ca.Function:
    """One ETD2RK step (Cox & Matthews 2002, eq. 22)::

    a  = e^{hL} x + h phi1 N(x) = x + h phi1 f(x)          (as h phi1 L = e^{hL} - I)
    x+ = a + h phi2 (N(a) - N(x)) = a + h phi2 (f(a) - f(x) - L (a - x))
    """
    x = ca.MX.sym("x", nx)
    w = ca.MX.sym("w", nw)
    c = {k: ca.MX.sym(k, nx, nx) for k in ETD2RK_MATRICES}
    fx = f(x, w)
    a = x + ca.mtimes(c["P1"], fx)
    x_next = a + ca.mtimes(c["P2"], f(a, w) - fx - ca.mtimes(c["L"], a - x))
    return ca.Function("etd2_step", [x, w, *c.values()], [x_next])


def etd_step(f: ca.Function, nx: int, nw: int) -> ca.Function:
    """One ETDRK4 step ``(x, w, E2, Q, G1, F1, F2, F3, G2, G3) -> x+`` as a casadi Function.

    Cox & Matthews' stages with ``N(y) = f(y) - L y`` written in ``f``, using
    ``Q L = e^{hL/2} - I`` (``Q = h/2 phi1(hL/2)``)::

        a  = x + Q f(x)
        b  = E2 (x - a) + a + Q f(a)
        c  = E2 (a - 2 b + x) + 2 b - x + Q (2 f(b) - f(x))
        x+ = G1 x + F1 f(x) + F2 (f(a) + f(b)) + F3 f(c) - G2 (a + b) - G3 c

    with ``G1 = e^{hL} - F1 L``, ``G2 = F2 L``, ``G3 = F3 L`` formed once per linearisation:
    11 dense products per step instead of 14 (the four ``L y``), and the linear propagator
    is still ``e^{hL}`` (to the round-off of ``G1``): for ``f = L x``, ``x+ = e^{hL} x``.
    """
    x = ca.MX.sym("x", nx)
    w = ca.MX.sym("w", nw)
    c = {k: ca.MX.sym(k, nx, nx) for k in ETDRK4_MATRICES}
    E2, Q = c["E2"], c["Q"]
    fx = f(x, w)
    a = x + ca.mtimes(Q, fx)
    fa = f(a, w)
    b = ca.mtimes(E2, x - a) + a + ca.mtimes(Q, fa)
    fb = f(b, w)
    cc = ca.mtimes(E2, a - 2 * b + x) + (2 * b - x) + ca.mtimes(Q, 2 * fb - fx)
    fc = f(cc, w)
    x_next = (
        ca.mtimes(c["G1"], x)
        + ca.mtimes(c["F1"], fx)
        + ca.mtimes(c["F2"], fa + fb)
        + ca.mtimes(c["F3"], fc)
        - ca.mtimes(c["G2"], a + b)
        - ca.mtimes(c["G3"], cc)
    )
    return ca.Function("etd_step", [x, w, *c.values()], [x_next])


@dataclass
class RelinPolicy:
    """When to refresh the linear part: hinge angle change (rad), rate change (rad/s)."""

    d_angle: float = np.deg2rad(2.0)
    d_rate: float = 0.01


class ETDRK4:
    """ETDRK4 integrator of ``x' = f(x, w)`` with ``w`` piecewise constant.

    Parameters
    ----------
    f
        casadi ``Function (x, w) -> x_dot``.
    f_graph
        Optional code-generable form of ``f``: the step blocks are then compiled to C.
    jac
        casadi ``Function (x, w) -> df/dx`` (dense, any accuracy: only efficiency and
        the size of the explicit part depend on it).
    h
        Step (s).
    angle_idx, rate_idx
        Indices of ``x`` (hinge angles, rates) checked by the refresh policy.
    quat_idx
        The quaternion, normalised at the end of every block.
    """

    def __init__(
        self,
        f: ca.Function,
        jac: ca.Function,
        *,
        h: float,
        angle_idx: np.ndarray,
        rate_idx: np.ndarray,
        quat_idx: slice | None = None,
        policy: RelinPolicy | None = None,
        f_graph: ca.Function | None = None,
    ) -> None:
        self.f, self.jac, self.h = f, jac, float(h)
        # With a code-generable f the step blocks are compiled to C (no casadi VM per step).
        self._f_step = f_graph if f_graph is not None else f
        self._compile = f_graph is not None
        self.nx = f.size1_in(0)
        self.nw = f.size1_in(1)
        self.angle_idx, self.rate_idx, self.quat_idx = angle_idx, rate_idx, quat_idx
        self.policy = policy or RelinPolicy()
        self._x_lin: np.ndarray | None = None
        self._consts: list[np.ndarray] = []
        self._step: ca.Function | None = None
        self._maps: dict[int, ca.Function] = {}
        self.n_relin = 0

    def _needs_relin(self, x: np.ndarray) -> bool:
        if self._x_lin is None:
            return True
        xl = self._x_lin
        da = np.max(np.abs(x[self.angle_idx] - xl[self.angle_idx]), initial=0.0)
        dr = np.max(np.abs(x[self.rate_idx] - xl[self.rate_idx]), initial=0.0)
        return bool(da > self.policy.d_angle or dr > self.policy.d_rate)

    def relinearise(self, x: np.ndarray, w: np.ndarray) -> None:
        """Refresh the linear part at ``x`` (Jacobian + phi-functions; no casadi rebuild)."""
        L = np.array(self.jac(x, w))
        cons = etd_constants(L, self.h)
        self._consts = [cons[k] for k in ETDRK4_MATRICES]
        self._x_lin = np.array(x, dtype=float)
        self.n_relin += 1

    def advance(self, x: np.ndarray, w: np.ndarray, n_steps: int) -> np.ndarray:
        """Take ``n_steps`` steps from ``x`` with constant ``w``; returns (nx, n_steps)."""
        if self._needs_relin(x):
            self.relinearise(x, w)
        F = self._maps.get(n_steps)
        if F is None:
            if self._step is None:
                self._step = etd_step(self._f_step, self.nx, self.nw)
            # Unrolled loop: the matrices enter once per call (mapaccum would copy them
            # for every step).
            xs = ca.MX.sym("x", self.nx)
            ws = ca.MX.sym("w", self.nw)
            cs = [ca.MX.sym(k, self.nx, self.nx) for k in ETDRK4_MATRICES]
            cols, y = [], xs
            for _ in range(n_steps):
                y = self._step(y, ws, *cs)
                cols.append(y)
            F = ca.Function(f"etd_block_{n_steps}", [xs, ws, *cs], [ca.horzcat(*cols)])
            if self._compile:
                from acs.sim.compile import compile_function, vector_opt

                F, _ = compile_function(F, opt=vector_opt())
            self._maps[n_steps] = F
        X = np.array(F(x, w, *self._consts))
        if self.quat_idx is not None:
            q = X[self.quat_idx, -1]
            X[self.quat_idx, -1] = q / np.linalg.norm(q)
        return X
