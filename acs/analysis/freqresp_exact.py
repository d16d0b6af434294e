"""Accuracy safeguards of :class:`acs.analysis.freqresp.ModalResponse`.

* :func:`rigid_tolerance` -- the radius below which a pole is a (possibly rounding-split)
  rigid-body pole at the origin, not a mode;
* :class:`SchurEvaluator` -- ``C (x I - T)^-1 B`` by back substitution on the complex Schur
  form ``T`` of the balanced ``A``: backward stable (the Schur form is an orthogonal
  similarity computed to ``O(eps ||A_bal||)``, the triangular solve is backward stable), no
  eigenvector enters, ``O(n^2)`` per point. It is the reference of the modal form's
  self-check and the evaluator used when that check fails;
* :func:`check_points` -- where the self-check compares the two;
* :func:`contour_residues` -- residues (and poles) of the accurate evaluator by the
  trapezoid rule on a circle around each pole.

Rigid-body tolerance
--------------------
A double pole at 0 (a Jordan block ``[[0, a], [0, 0]]``) perturbed by ``delta`` splits into
``+-sqrt(a delta)``; with ``a <= ||A_bal||`` and a realisation correct to ``k eps ||A_bal||``
the split is at most ``sqrt(k eps) ||A_bal||``. Poles with

``|s| <= RIGID_C sqrt(eps) ||A_bal||_1``,  ``RIGID_C = 10``,

(``s = log(z) / dt`` and ``||A_bal||_1 / dt`` for a discrete system) are therefore rigid: they
cover a realisation wrong by up to ``100 eps`` relative in the worst-case coupling, and
typical splits (``control.ss(tf)`` with slycot: ``7e-10`` rad/s at ``||A_bal||_1 = 19``, a
tolerance of ``2.8e-6``) lie orders of magnitude inside. The tolerance is ``1.5e-7`` of the
fastest dynamics: for a plant whose largest mode is 20 Hz (``||A_bal||_1 ~ 130`` rad/s)
``2e-5`` rad/s, so a 1e-3 Hz structural mode (``6.3e-3`` rad/s) is still a mode.
Gravity-gradient librations (``~ 1e-3`` rad/s, about the orbit rate) lie above it for any
plant whose ``||A_bal||_1`` is below ~``5e3`` rad/s: they are real oscillatory poles and are
listed by :meth:`~acs.analysis.freqresp.ModalResponse.modes`, named after their dominant
(attitude) state; callers that want structural modes only pass ``omega_min``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

ComplexArray = NDArray[np.complex128]

#: ``c`` of the rigid-body tolerance ``c sqrt(eps) ||A_bal||_1`` (see the module docstring).
RIGID_C = 10.0

#: Points of the trapezoid rule on each residue contour; radius 0.4 of the distance to the
#: nearest other pole, so the rule's error is below ``0.4**48 = 8e-20`` of ``max |G|`` there.
CONTOUR_POINTS = 48
CONTOUR_RADIUS = 0.4


def rigid_tolerance(A_bal: np.ndarray, dt: float) -> float:
    """``RIGID_C sqrt(eps) ||A_bal||_1`` in rad/s (divided by ``dt`` for a discrete system)."""
    nrm = float(np.linalg.norm(A_bal, 1)) if A_bal.size else 0.0
    tol = RIGID_C * np.sqrt(np.finfo(float).eps) * nrm
    return tol / dt if dt else tol


def s_image(x: ComplexArray, dt: float) -> ComplexArray:
    """``x`` (continuous) or ``log(x) / dt`` (discrete; ``z = 0`` maps to ``-inf``)."""
    x = np.asarray(x, complex)
    if not dt:
        return x
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.log(x) / dt


class SchurEvaluator:
    """``C (x I - T)^-1 B`` for an upper-triangular complex ``T``, vectorised over ``x``.

    Parameters
    ----------
    T : (n, n) complex upper triangular (complex Schur form).
    B : (n, nu), C : (ny, n) in the same coordinates.
    """

    def __init__(self, T: ComplexArray, B: ComplexArray, C: ComplexArray) -> None:
        self.T, self.B, self.C = T, B, C

    def __call__(self, x: ComplexArray) -> ComplexArray:
        """``(len(x), ny * nu)``; ``inf``/``nan`` exactly on a pole."""
        x = np.atleast_1d(np.asarray(x, complex))
        T, n, nu = self.T, self.T.shape[0], self.B.shape[1]
        ny = self.C.shape[0]
        if n == 0:
            return np.zeros((x.size, ny * nu), complex)
        y = np.empty((x.size, n, nu), complex)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            for i in range(n - 1, -1, -1):
                acc = np.broadcast_to(self.B[i], (x.size, nu)).copy()
                if i < n - 1:
                    acc += np.einsum("j,wju->wu", T[i, i + 1 :], y[:, i + 1 :, :])
                y[:, i, :] = acc / (x - T[i, i])[:, None]
            return (self.C[None] @ y).reshape(x.size, ny * nu)


class DirectEvaluator:
    """``C (x I - A)^-1 B`` by one LU solve per point (batched ``numpy.linalg.solve``) on the
    balanced matrices themselves, ``O(n^3)`` per point. Partial-pivoting LU has a backward
    error bounded entrywise by ``|L| |U|``, so exact zeros of the realisation stay exact: a
    rigid block that is numerically nilpotent keeps its tiny couplings, which no orthogonal
    (Schur, Hessenberg) reduction does (its ``eps ||A||`` error splits a double pole at 0 by
    ``sqrt(eps ||A||)``, a relative error ``(split / w)^2`` at low frequency)."""

    def __init__(self, A: np.ndarray, B: np.ndarray, C: np.ndarray) -> None:
        self.A, self.B, self.C = A, B.astype(complex), C.astype(complex)

    def __call__(self, x: ComplexArray) -> ComplexArray:
        x = np.atleast_1d(np.asarray(x, complex))
        n, nu, ny = self.A.shape[0], self.B.shape[1], self.C.shape[0]
        out = np.empty((x.size, ny * nu), complex)
        eye = np.eye(n)
        step = max(1, int(2e6 // max(n * n, 1)))
        for a in range(0, x.size, step):
            xs = x[a : a + step]
            M = xs[:, None, None] * eye[None] - self.A[None]
            try:
                Y = np.linalg.solve(M, np.broadcast_to(self.B, (xs.size, n, nu)))
            except np.linalg.LinAlgError:  # a point exactly on a pole
                Y = np.empty((xs.size, n, nu), complex)
                for i in range(xs.size):
                    try:
                        Y[i] = np.linalg.solve(M[i], self.B)
                    except np.linalg.LinAlgError:
                        Y[i] = np.inf
            with np.errstate(invalid="ignore"):
                out[a : a + step] = (self.C[None] @ Y).reshape(xs.size, -1)
        return out


#: Largest state dimension for which the accurate evaluator is :class:`DirectEvaluator`
#: (``O(n^3)`` per point); :class:`SchurEvaluator` (``O(n^2)``) above.
DIRECT_MAX_STATES = 120


def check_points(
    poles: ComplexArray,
    kappa: np.ndarray,
    dense: ComplexArray,
    dt: float,
    tol_s: float,
    check_tol: float,
) -> ComplexArray:
    """Points (``s`` or ``z`` plane) of the modal form's self-check.

    Sixteen log-spaced points on the axis from 1e-3 of the slowest non-rigid pole to ten
    times the fastest (Nyquist at most), four more down to where a rigid pole split by
    ``eps_r`` (computed, ``<= tol_s``) would err by ``100 check_tol`` (``(eps_r / w)^2``
    relative: ``w = eps_r / (10 sqrt(check_tol))``), and one beside each of the (at most 24)
    oscillatory poles with the largest eigenvalue condition numbers ``kappa``: ``s = j Im p +
    max(|Re p|, 1e-3 |p|)``, where that pole's term dominates and its residue error shows.
    """
    s_all = s_image(np.concatenate([poles, dense]), dt)
    mag = np.abs(s_all)
    mag = mag[np.isfinite(mag) & (mag > tol_s)]
    lo, hi = (mag.min() / 1e3, mag.max() * 10.0) if mag.size else (1e-2, 1e2)
    if dt:
        hi = min(hi, np.pi / dt)
        lo = min(lo, hi / 10.0)
    pts = [1j * np.geomspace(lo, hi, 16)]
    split = np.abs(s_all)
    split = split[np.isfinite(split) & (split <= tol_s) & (split > 0.0)]
    if split.size:  # a split rigid pole errs by (split / w)^2 relative: look where that is big
        w_low = split.max() / np.sqrt(check_tol) / 10.0
        if w_low < lo:
            pts.append(1j * np.geomspace(w_low, lo, 4))
    s = s_image(poles, dt)
    osc = np.flatnonzero(np.isfinite(s) & (s.imag > 0.0) & (np.abs(s) > tol_s))
    if osc.size:
        pick = osc[np.argsort(-kappa[osc])][:24]
        sp = s[pick]
        pts.append(1j * sp.imag + np.maximum(np.abs(sp.real), 1e-3 * np.abs(sp)))
    out = np.concatenate(pts)
    out = out[np.abs(out) > 1.01 * tol_s]  # G is inf at the rigid poles by convention
    return np.exp(out * dt) if dt else out


def normwise_error(G: ComplexArray, R: ComplexArray) -> float:
    """``max_x max|G - R| / max|R|`` over points (rows) of flattened responses."""
    scale = np.max(np.abs(R), axis=1)
    ok = np.isfinite(scale) & (scale > 0)
    if not np.any(ok):
        return 0.0
    with np.errstate(invalid="ignore"):
        err = np.max(np.abs(G[ok] - R[ok]), axis=1) / scale[ok]
    return float(np.max(np.where(np.isfinite(err), err, np.inf)))


def contour_residues(
    evaluate: Callable[[ComplexArray], ComplexArray],
    poles: ComplexArray,
    others: ComplexArray,
    residues: ComplexArray,
) -> tuple[ComplexArray, ComplexArray]:
    """Poles and residues ``(m,)``, ``(m, ny*nu)`` of ``evaluate`` (the accurate, flattened
    strictly proper part) around each of ``poles``.

    ``R = (1 / 2 pi j) oint G dx`` on the circle of radius ``r = CONTOUR_RADIUS d`` (``d``:
    distance to the nearest other pole, ``others`` included) by the trapezoid rule, exact for
    the enclosed pole and with error ``(r / d)^N`` from the rest; the pole is corrected by the
    first moment, ``p + <R, M_1> / <R, R>`` with ``M_1 = (1 / 2 pi j) oint (x - p) G dx``. The
    lower-half-plane pole of a pair gets the conjugate of its partner's. A pole closer to
    another than ``1e-7 |p|`` (a numerically repeated pole) keeps its modal residue: no circle
    separates it.
    """
    m = poles.size
    P, R = poles.copy(), residues.copy()
    allp = np.concatenate([poles, others])
    theta = np.exp(2j * np.pi * np.arange(CONTOUR_POINTS) / CONTOUR_POINTS)
    done = np.zeros(m, bool)
    for i in np.argsort(-poles.imag):  # upper half first, partners conjugated
        p = poles[i]
        if done[i]:
            continue
        if p.imag < 0.0:
            near = np.abs(poles - np.conj(p)) <= 1e-6 * max(abs(p), 1e-300)
            j = np.flatnonzero(done & near)
            if j.size:
                P[i], R[i], done[i] = np.conj(P[j[0]]), np.conj(R[j[0]]), True
                continue
        d = np.abs(allp - p)
        d[i] = np.inf
        dmin = float(d.min()) if d.size else np.inf
        if not np.isfinite(dmin):
            dmin = max(abs(p), 1.0)
        if dmin <= 1e-7 * max(abs(p), 1e-300):
            done[i] = True
            continue
        r = CONTOUR_RADIUS * dmin * theta
        Gx = evaluate(p + r)
        Ri = np.mean(Gx * r[:, None], axis=0)
        M1 = np.mean(Gx * (r * r)[:, None], axis=0)
        nrm = np.vdot(Ri, Ri).real
        if np.all(np.isfinite(Ri)) and nrm > 0.0:
            shift = np.vdot(Ri, M1) / nrm
            if abs(shift) < 0.5 * CONTOUR_RADIUS * dmin:
                P[i] = (p + shift).real if p.imag == 0.0 else p + shift
            R[i] = Ri.real if p.imag == 0.0 else Ri
        done[i] = True
    return P, R


__all__ = [
    "DIRECT_MAX_STATES",
    "RIGID_C",
    "DirectEvaluator",
    "SchurEvaluator",
    "check_points",
    "contour_residues",
    "normwise_error",
    "rigid_tolerance",
    "s_image",
]
