"""Input-output (simultaneous) disk margin, ``diskmargin(P, C)``'s ``MMIO``, against three
independent oracles.

(a) SISO closed form. With one input and one output the two disk factors multiply:
    ``1 + f_u f_y L = 0``. ``log D(alpha, sigma)`` is convex (the log of a disk that
    excludes 0 is the image of a subdisk under the convex univalent ``2 artanh``, Study's
    theorem), so ``log f_u + log f_y = log(-1/L)`` has a solution in it iff the symmetric
    one ``f_u = f_y = sqrt(-1/L)`` does: ``alpha_io = min_w |delta(sqrt(-1/L))|`` with
    ``delta(f) = (f - 1) / (a + b f)``, i.e. the io margin of ``L`` is the plain disk margin
    of the loop ``-sqrt(-L)`` (principal branch).
(b) Brute force on the coupled 2 x 2 spinning satellite (4 blocks: the D-scaling bound may
    be conservative): a ``mu`` lower bound (search over diagonal unitary ``Q`` of
    ``rho(M Q)``) at every grid frequency never exceeds the computed peak, the gap at the
    worst frequency is stated, and the perturbation it yields, inserted as complex gains
    ``f_i`` on both sides of the plant, makes ``I + F_y P F_u K`` singular (a check of the
    loop algebra independent of :func:`io_matrix`).
(c) Decoupled three-axis loop (6 blocks): the io margin is the worst channel's SISO io
    margin, to 1e-9.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from acs.analysis.disk import (
    io_disk_margin,
    io_matrix,
    mu_lower_bound,
    siso_disk_margin,
)

W = np.geomspace(1e-3, 1e3, 3000)


def _siso_pk(w):  # noqa: ANN001, ANN202
    """Rigid body with a lag, a PD with roll-off and 0.2 s of delay (a non-trivial phase)."""
    s = 1j * np.asarray(w, float)
    P = np.exp(-0.2 * s) / (s**2 * (0.5 * s + 1.0))
    K = (2.0 + 4.0 * s) / (0.1 * s + 1.0)
    return P[:, None, None], K[:, None, None]


def _closed_form_io(L, skew: float, w: np.ndarray) -> float:  # noqa: ANN001
    """(a): ``min_w |delta(sqrt(-1/L))|``, grid minimum refined by bounded minimisation."""
    a, b = 0.5 * (1.0 - skew), 0.5 * (1.0 + skew)

    def g(x):  # noqa: ANN001, ANN202
        h = np.sqrt(-1.0 / L(np.atleast_1d(x)) + 0j)
        return np.abs((h - 1.0) / (a + b * h))

    v = g(w)
    i = int(np.argmin(v))
    r = minimize_scalar(
        lambda x: float(g(x)[0]),
        bounds=(w[i - 1], w[i + 1]),
        method="bounded",
        options={"xatol": 1e-14},
    )
    return min(float(r.fun), float(v[i]))


@pytest.mark.parametrize("skew", [0.0, 0.5, -0.5])
def test_siso_io_margin_is_the_symmetric_split_closed_form(skew: float) -> None:
    def L(w):  # noqa: ANN001, ANN202
        P, K = _siso_pk(w)
        return (K @ P)[:, 0, 0]

    d = io_disk_margin(_siso_pk, W, skew=skew)
    # both sides refine the same smooth minimum over frequency (bounded search, 1e-10
    # relative in w: the value error is second order); the 2-block mu is exact: 1e-9
    assert d.alpha == pytest.approx(_closed_form_io(L, skew, W), rel=1e-9)
    # the same relation through the plain SISO disk margin of -sqrt(-L)
    root = siso_disk_margin(lambda w: -np.sqrt(-L(w) + 0j), W, skew=skew)
    assert d.alpha == pytest.approx(root.alpha, rel=1e-9)
    # perturbing both sides is worse than either alone
    alone = siso_disk_margin(L, W, skew=skew)
    assert d.alpha < alone.alpha
    assert d.method == "exact" and d.alpha_max is None


A_SPIN = 10.0


def _spin_pk(w, K=None):  # noqa: ANN001, ANN202
    s = 1j * np.asarray(w, float)[:, None, None]
    a = A_SPIN
    P = np.concatenate(
        [
            np.concatenate([s - a**2, a * (s + 1.0)], axis=2),
            np.concatenate([-a * (s + 1.0), s - a**2], axis=2),
        ],
        axis=1,
    ) / (s**2 + a**2)
    Kw = np.broadcast_to(np.eye(2) if K is None else np.asarray(K, float), P.shape)
    return P, Kw.astype(complex)


@pytest.mark.parametrize("K", [None, [[1.0, -2.0], [0.0, 1.0]]])
def test_coupled_two_by_two_within_the_mu_bounds(K) -> None:  # noqa: ANN001
    def pk(w):  # noqa: ANN001, ANN202
        return _spin_pk(w, K)

    w = np.geomspace(1e-3, 1e3, 2000)
    d = io_disk_margin(pk, w)
    assert d.method == "mu upper bound" and d.alpha_max is not None
    # the true margin lies in [alpha, alpha_max]; the gap found here is below 1e-6
    # relative (D-scaling is tight on this 4-block example)
    assert d.alpha <= d.alpha_max * (1.0 + 1e-12)
    assert d.alpha_max / d.alpha - 1.0 < 1e-6
    # no grid frequency has a mu lower bound above the computed peak 1/alpha
    M = io_matrix(*pk(w))
    lbs = np.array([mu_lower_bound(Mi, starts=1)[0] for Mi in M[::50]])
    assert lbs.max() * d.alpha <= 1.0 + 1e-9
    # the destabilising perturbation at the worst frequency, of size 1/lb, inserted as
    # complex disk factors on the plant inputs and outputs: I + F_y P F_u K is singular
    Mw = io_matrix(*pk(np.array([d.omega])))[0]
    lb, q = mu_lower_bound(Mw)
    lam = np.linalg.eigvals(Mw * q[None, :])
    lam = lam[np.argmax(np.abs(lam))]
    delta = q / lam
    assert np.allclose(np.abs(delta), 1.0 / lb, rtol=1e-12)
    f = (1.0 + 0.5 * delta) / (1.0 - 0.5 * delta)  # sigma = 0
    P, Kw = (x[0] for x in pk(np.array([d.omega])))
    ret = np.eye(2) + np.diag(f[2:]) @ P @ np.diag(f[:2]) @ Kw
    sv = np.linalg.svd(ret, compute_uv=False)
    assert sv[-1] / sv[0] < 1e-7  # singular to the accuracy of the phase search
    # and simultaneous io perturbations are worse than input-only or output-only ones
    from acs.analysis.disk import multiloop_disk_margin

    at_input = multiloop_disk_margin(lambda x: (lambda P, K: K @ P)(*pk(x)), w)
    assert d.alpha < at_input.alpha


KP, KD, J, TAU = (4.0, 2.0, 6.0), (40.0, 30.0, 50.0), 100.0, (0.3, 0.5, 0.2)


def _axis(i: int, w):  # noqa: ANN001, ANN202
    s = 1j * np.asarray(w, float)
    return np.exp(-TAU[i] * s) / (J * s**2), (KP[i] + KD[i] * s) / (0.05 * s + 1.0)


def _decoupled_pk(w):  # noqa: ANN001, ANN202
    nw = np.atleast_1d(w).size
    P = np.zeros((nw, 3, 3), complex)
    K = np.zeros((nw, 3, 3), complex)
    for i in range(3):
        P[:, i, i], K[:, i, i] = _axis(i, np.atleast_1d(w))
    return P, K


def test_decoupled_loop_io_margin_is_the_worst_channel() -> None:
    w = np.geomspace(1e-3, 1e2, 3000)
    d = io_disk_margin(_decoupled_pk, w, channels=("T_x", "T_y", "T_z"))
    per_axis = []
    for i in range(3):
        per_axis.append(_closed_form_io(lambda x, i=i: np.prod(_axis(i, x), axis=0), 0.0, w))
    # 6 blocks: an upper bound in general, but exact for a block-diagonal (decoupled) matrix;
    # both sides refine the same smooth minimum: 1e-9 relative
    assert d.alpha == pytest.approx(min(per_axis), rel=1e-9)
    assert d.alpha_max == pytest.approx(d.alpha, rel=1e-9)


def _decoupled_loop():  # noqa: ANN202
    """Three rigid axes, attitude sensors only, PD with roll-off ``tau``: the plant and
    controller of :func:`_decoupled_pk` as a FeedbackLoop (no delay)."""
    import control as ct

    from acs.analysis import FeedbackLoop

    tau = 0.05
    A = np.zeros((6, 6))
    B = np.zeros((6, 3))
    C = np.zeros((3, 6))
    for i in range(3):
        A[2 * i, 2 * i + 1] = 1.0
        B[2 * i + 1, i] = 1.0 / J
        C[i, 2 * i] = 1.0
    ax = ("x", "y", "z")
    ys, us = [f"theta_{a}" for a in ax], [f"T_{a}" for a in ax]
    P = ct.ss(A, B, C, 0, inputs=us, outputs=ys, name="rigid")
    Kd = np.diag([KD[i] / tau for i in range(3)])
    Kc = np.diag([KP[i] - KD[i] / tau for i in range(3)])
    K = ct.ss(-np.eye(3) / tau, np.eye(3) / tau, Kc, Kd, inputs=ys, outputs=us, name="pd")
    return FeedbackLoop(P, K, name="rigid")


def test_analyse_loop_reports_the_io_margin() -> None:
    """analyse_loop's io_disk (both points analysed) on the decoupled loop of (c) without
    delay: the worst axis's closed form to 1e-9 (same reasoning as (c))."""
    from acs.analysis import AnalysisSettings, LoopPoint, analyse_loop

    loop = _decoupled_loop()
    a = analyse_loop(loop, settings=AnalysisSettings(flexible=None))
    assert a.io_disk is not None
    assert a.io_disk.channels == ("T_x", "T_y", "T_z", "theta_x", "theta_y", "theta_z")
    w = np.geomspace(1e-4, 1e2, 4000)

    def l_axis(i: int):  # noqa: ANN202
        def L(x):  # noqa: ANN001, ANN202
            s = 1j * np.asarray(x, float)
            return (KP[i] + KD[i] * s) / (0.05 * s + 1.0) / (J * s**2)

        return L

    want = min(_closed_form_io(l_axis(i), 0.0, w) for i in range(3))
    assert a.io_disk.alpha == pytest.approx(want, rel=1e-9)
    one = analyse_loop(loop, settings=AnalysisSettings(flexible=None, points=(LoopPoint.INPUT,)))
    assert one.io_disk is None
