"""Linear-quadratic regulators (continuous and discrete), Bryson's rule, weight checks.

Continuous: minimise ``int (x'Qx + u'Ru + 2x'Nu) dt`` for ``x' = Ax + Bu``; ``S`` solves the
CARE ``A'S + SA - (SB + N) R^-1 (B'S + N') + Q = 0`` and ``K = R^-1 (B'S + N')``.

Discrete: minimise ``sum (x'Qx + u'Ru + 2x'Nu)`` for ``x+ = Ax + Bu``; ``S`` solves the DARE
``A'SA - S - (A'SB + N)(R + B'SB)^-1 (B'SA + N') + Q = 0`` and
``K = (R + B'SB)^-1 (B'SA + N')``. In both cases ``u = -K x``.

Both are solved with :func:`scipy.linalg.solve_continuous_are` /
:func:`scipy.linalg.solve_discrete_are`; the result carries the relative Riccati residual
so callers (and tests) can check the solution, and the closed-loop eigenvalues.

Bryson's rule [1]_: ``Q_ii = 1 / x_i,max^2``, ``R_ii = 1 / u_i,max^2`` — each state and input
weighted by the inverse square of its largest acceptable excursion.

References
----------
.. [1] A. E. Bryson, Y.-C. Ho, *Applied Optimal Control*, 1975, §5.4.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike, NDArray

from acs.design.errors import DesignError
from acs.errors import AcsNumericalError

FloatArray = NDArray[np.float64]

__all__ = ["LqrResult", "bryson", "check_weight", "dlqr", "lqr"]


@dataclass(frozen=True, kw_only=True)
class LqrResult:
    """Gain ``K`` (u = -K x), Riccati solution ``S``, closed-loop eigenvalues, residual.

    ``residual`` is the Frobenius norm of the Riccati equation's left-hand side divided by
    that of its largest term.
    """

    K: FloatArray
    S: FloatArray
    poles: NDArray[Any]
    residual: float
    discrete: bool


def check_weight(
    M: ArrayLike, name: str, *, size: int, definite: bool, where: str = ""
) -> FloatArray:
    """Return ``M`` as a symmetric float matrix after checking shape, symmetry and
    semi-definiteness (``definite``: positive definite)."""
    pre = f"{where}: " if where else ""
    A = np.asarray(M, dtype=float)
    if A.ndim == 1:
        A = np.diag(A)
    if A.shape != (size, size):
        raise DesignError(f"{pre}{name} must be {size} x {size}, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise DesignError(f"{pre}{name} must be finite")
    scale = max(float(np.max(np.abs(A))), 1e-300)
    if np.max(np.abs(A - A.T)) > 1e-10 * scale:
        raise DesignError(f"{pre}{name} must be symmetric")
    A = 0.5 * (A + A.T)
    ev = np.linalg.eigvalsh(A) if size else np.zeros(0)
    lo = float(ev.min()) if size else 0.0
    if definite and lo <= 0.0:
        raise DesignError(f"{pre}{name} must be positive definite, got eigenvalue {lo:.3g}")
    if not definite and lo < -1e-12 * scale:
        raise DesignError(f"{pre}{name} must be positive semi-definite, got eigenvalue {lo:.3g}")
    return A


def bryson(x_max: Sequence[float], u_max: Sequence[float]) -> tuple[FloatArray, FloatArray]:
    """Diagonal weights ``(Q, R)`` by Bryson's rule: ``Q_ii = 1 / x_max_i^2``,
    ``R_ii = 1 / u_max_i^2``.

    Parameters
    ----------
    x_max
        Largest acceptable excursion of each state (> 0; ``inf`` = the state is not
        weighted).
    u_max
        Largest acceptable value of each input (> 0 and finite).

    Raises
    ------
    DesignError
        A maximum is not > 0, or an input maximum is infinite.
    """
    xs = np.asarray(x_max, dtype=float)
    us = np.asarray(u_max, dtype=float)
    if np.any(~(xs > 0)) or np.any(~(us > 0)) or np.any(np.isinf(us)):
        raise DesignError(
            f"Bryson maxima must be > 0 (states may be inf = unweighted, inputs finite), got "
            f"x_max = {xs.tolist()}, u_max = {us.tolist()}"
        )
    return np.diag(1.0 / xs**2), np.diag(1.0 / us**2)


def _check(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, N: ArrayLike | None
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n = A.shape[0]
    if A.ndim != 2 or A.shape != (n, n) or B.ndim != 2 or B.shape[0] != n:
        raise DesignError(f"LQR: A must be n x n and B n x m, got {A.shape} and {B.shape}")
    m = B.shape[1]
    Qc = check_weight(Q, "Q", size=n, definite=False)
    Rc = check_weight(R, "R", size=m, definite=True)
    Nc = np.zeros((n, m)) if N is None else np.asarray(N, dtype=float)
    if Nc.shape != (n, m):
        raise DesignError(f"LQR: N must be {n} x {m}, got {Nc.shape}")
    # The joint weight [[Q, N], [N', R]] must be PSD.
    W = np.block([[Qc, Nc], [Nc.T, Rc]])
    if np.linalg.eigvalsh(W).min() < -1e-10 * max(1.0, np.abs(W).max()):
        raise DesignError("LQR: the joint weight [[Q, N], [N', R]] must be positive semi-definite")
    return A, B, Qc, Rc, Nc


def lqr(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, *, N: ArrayLike | None = None
) -> LqrResult:
    """Continuous-time LQR of ``x' = A x + B u`` with cost ``int (x'Qx + u'Ru + 2x'Nu) dt``.

    Solves the CARE with :func:`scipy.linalg.solve_continuous_are` and returns
    ``K = R^-1 (B'S + N')`` for ``u = -K x`` (equations in the module docstring).

    Parameters
    ----------
    A, B
        ``n x n`` and ``n x m`` system matrices.
    Q, R, N
        State weight (``n x n``, symmetric PSD), input weight (``m x m``, symmetric
        positive definite), cross weight (``n x m``, default zero); ``[[Q, N], [N', R]]``
        must be PSD.

    Returns
    -------
    LqrResult
        ``K``, ``S``, the closed-loop eigenvalues of ``A - B K`` and the relative residual
        of the CARE (``discrete=False``).

    Raises
    ------
    DesignError
        Wrong shapes or weights that are not symmetric/definite as required.
    AcsNumericalError
        No stabilising Riccati solution.
    """
    A, B, Q, R, N = _check(A, B, Q, R, N)
    try:
        S = sla.solve_continuous_are(A, B, Q, R, s=N)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise AcsNumericalError(
            f"LQR: no stabilising Riccati solution ((A, B) not stabilisable or (Q, A) with an "
            f"unobservable mode on the imaginary axis?): {exc}"
        ) from None
    S = 0.5 * (S + S.T)
    K = np.linalg.solve(R, B.T @ S + N.T)
    SB = S @ B + N
    terms = [A.T @ S, S @ A, SB @ np.linalg.solve(R, SB.T), Q]
    res = terms[0] + terms[1] - terms[2] + terms[3]
    return LqrResult(
        K=K,
        S=S,
        poles=np.linalg.eigvals(A - B @ K),
        residual=_relative(res, terms),
        discrete=False,
    )


def dlqr(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, *, N: ArrayLike | None = None
) -> LqrResult:
    """Discrete-time LQR of ``x+ = A x + B u`` with cost ``sum (x'Qx + u'Ru + 2x'Nu)``.

    Solves the DARE with :func:`scipy.linalg.solve_discrete_are`, then refines ``S`` by up
    to 3 Newton (Hewer) steps while the relative residual exceeds 1e-13 and decreases;
    ``K = (R + B'SB)^-1 (B'SA + N')`` for ``u = -K x`` (see the module docstring).

    Parameters
    ----------
    A, B
        ``n x n`` and ``n x m`` system matrices.
    Q, R, N
        State weight (``n x n``, symmetric PSD), input weight (``m x m``, symmetric
        positive definite), cross weight (``n x m``, default zero); ``[[Q, N], [N', R]]``
        must be PSD.

    Returns
    -------
    LqrResult
        ``K``, ``S``, the closed-loop eigenvalues of ``A - B K`` and the relative residual
        of the DARE (``discrete=True``).

    Raises
    ------
    DesignError
        Wrong shapes or weights that are not symmetric/definite as required.
    AcsNumericalError
        No stabilising Riccati solution.
    """
    A, B, Q, R, N = _check(A, B, Q, R, N)
    try:
        S = sla.solve_discrete_are(A, B, Q, R, s=N)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise AcsNumericalError(
            f"discrete LQR: no stabilising Riccati solution ((A, B) not stabilisable or (Q, A) "
            f"with an unobservable mode on the unit circle?): {exc}"
        ) from None
    S = 0.5 * (S + S.T)
    K, res = _dare_residual(A, B, Q, R, N, S)
    # Newton (Hewer) refinement: one Stein equation per step, quadratic convergence. The
    # Schur-method solution loses digits on lightly damped, badly scaled flexible plants.
    for _ in range(3):
        if res <= 1e-13:
            break
        Acl = A - B @ K
        S_new = sla.solve_discrete_lyapunov(Acl.T, Q - N @ K - K.T @ N.T + K.T @ R @ K)
        S_new = 0.5 * (S_new + S_new.T)
        K_new, res_new = _dare_residual(A, B, Q, R, N, S_new)
        if not res_new < res:
            break
        S, K, res = S_new, K_new, res_new
    return LqrResult(
        K=K,
        S=S,
        poles=np.linalg.eigvals(A - B @ K),
        residual=res,
        discrete=True,
    )


def _dare_residual(
    A: FloatArray, B: FloatArray, Q: FloatArray, R: FloatArray, N: FloatArray, S: FloatArray
) -> tuple[FloatArray, float]:
    """Gain and relative DARE residual for a candidate ``S``."""
    G = R + B.T @ S @ B
    H = B.T @ S @ A + N.T
    K = np.asarray(np.linalg.solve(G, H), dtype=float)
    terms = [A.T @ S @ A, S, H.T @ K, Q]
    return K, _relative(terms[0] - terms[1] - terms[2] + terms[3], terms)


def _relative(res: FloatArray, terms: list[FloatArray]) -> float:
    scale = max(float(np.linalg.norm(t)) for t in terms)
    return float(np.linalg.norm(res)) / scale if scale > 0 else 0.0


def is_stable(poles: ArrayLike, *, discrete: bool, tol: float = 0.0) -> bool:
    """Hurwitz (``Re < -tol``) or Schur (``|z| < 1 - tol``)."""
    p = np.asarray(poles)
    if discrete:
        return bool(np.all(np.abs(p) < 1.0 - tol))
    return bool(np.all(p.real < -tol))


def damping_of(pole: complex, *, dt: float | None = None) -> tuple[float, float]:
    """``(freq_hz, zeta)`` of a pole (discrete poles mapped by ``s = log(z) / dt``)."""
    s = complex(pole)
    if dt is not None:
        s = complex(np.log(s)) / dt if s != 0 else complex(-np.inf)
    wn = abs(s)
    if not math.isfinite(wn):
        return math.inf, 1.0
    return wn / (2 * math.pi), (-s.real / wn if wn > 0 else 1.0)
