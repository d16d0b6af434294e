"""Sampled loops with delays of any length: the exact realisation against a brute-force
simulation, the per-pole sampled image against the realisation, and the phase/delay margins
of a rigid-body PD loop with sensor latency against the closed-form modified z-transform."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
import scipy.linalg as sla
from scipy.optimize import brentq

from acs.analysis import FeedbackLoop, LoopPoint, analyse_loop
from acs.analysis.sampling import folded_frequency, pole_image, sample_with_delays, split_delay


def _plant() -> tuple[np.ndarray, ...]:
    """Rigid body + one 3 Hz mode, 2 inputs, 3 outputs (one with feedthrough)."""
    rng = np.random.default_rng(0)
    w, z = 2 * np.pi * 3.0, 0.01
    A = np.zeros((4, 4))
    A[0, 1] = A[2, 3] = 1.0
    A[3, 2], A[3, 3] = -w * w, -2 * z * w
    B = np.array([[0, 0], [1, 0.3], [0, 0], [0.5, 1]])
    C = rng.normal(size=(3, 4))
    D = np.zeros((3, 2))
    D[2, 0] = 0.2
    return A, B, C, D


def _brute_force(A, B, C, D, dt, u, tau_a, taus):  # noqa: ANN001
    """``y_i(t_k - tau_i)`` with ``u_k`` applied over ``[t_k + tau_a, t_{k+1} + tau_a)``,
    integrated exactly piece by piece between the command switches."""
    n = A.shape[0]
    N = u.shape[0]

    def w_of(t: float) -> np.ndarray:
        k = int(np.floor((t - tau_a) / dt + 1e-12))
        return u[k] if 0 <= k < N else np.zeros(u.shape[1])

    def y_at(t: float) -> np.ndarray:
        cuts = sorted({0.0, t} | {k * dt + tau_a for k in range(N) if 0 < k * dt + tau_a < t})
        x = np.zeros(n)
        for a, b in zip(cuts[:-1], cuts[1:], strict=False):
            M = np.zeros((n + B.shape[1],) * 2)
            M[:n, :n], M[:n, n:] = A * (b - a), B * (b - a)
            E = sla.expm(M)
            x = E[:n, :n] @ x + E[:n, n:] @ w_of(0.5 * (a + b))
        return C @ x + D @ w_of(t)

    ts = np.arange(N) * dt
    return np.array(
        [[y_at(tk - taus[i])[i] if tk >= taus[i] else 0.0 for i in range(len(taus))] for tk in ts]
    )


@pytest.mark.parametrize("tau_a", [0.0, 0.03, 0.1, 0.25])
def test_realisation_matches_brute_force(tau_a: float) -> None:
    # Exact to rounding: 1e-12 on outputs of order 1 (30 samples of matrix exponentials).
    A, B, C, D = _plant()
    dt, taus = 0.1, [0.0, 0.35, 0.06]
    Ad, Bd, Cd, Dd, _ = sample_with_delays(A, B, C, D, dt, input_delay=tau_a, output_delays=taus)
    u = np.random.default_rng(1).normal(size=(30, 2))
    x = np.zeros(Ad.shape[0])
    y = []
    for k in range(u.shape[0]):
        y.append(Cd @ x + Dd @ u[k])
        x = Ad @ x + Bd @ u[k]
    np.testing.assert_allclose(
        np.array(y), _brute_force(A, B, C, D, dt, u, tau_a, taus), atol=1e-12
    )


def test_pole_image_sums_to_the_realisation() -> None:
    # Two damped modes (no rigid pole, no feedthrough): the sampled plant is the sum of the
    # images of its four poles. Agreement 1e-11 relative (eigenvector round-off).
    w1, w2, z = 2 * np.pi * 1.3, 2 * np.pi * 7.7, 0.02
    A = np.zeros((4, 4))
    A[0, 1] = A[2, 3] = 1.0
    A[1, 0], A[1, 1] = -w1 * w1, -2 * z * w1
    A[3, 2], A[3, 3] = -w2 * w2, -2 * z * w2
    B = np.array([[0.0], [1.0], [0.0], [0.7]])
    C = np.array([[1.0, 0, 1.0, 0], [0, 1.0, 0, -2.0]])
    D = np.zeros((2, 1))
    dt, tau_a, taus = 0.1, 0.13, np.array([0.0, 0.27])
    Ad, Bd, Cd, Dd, _ = sample_with_delays(A, B, C, D, dt, input_delay=tau_a, output_delays=taus)
    zs = np.exp(1j * np.linspace(0.05, np.pi - 0.05, 40))
    direct = np.array([Cd @ np.linalg.solve(zk * np.eye(Ad.shape[0]) - Ad, Bd) + Dd for zk in zs])
    lam, V = np.linalg.eig(A)
    W = np.linalg.inv(V)
    img = sum(
        pole_image(lam[k], np.outer(C @ V[:, k], W[k] @ B), zs, dt, tau_a + taus) for k in range(4)
    )
    np.testing.assert_allclose(img, direct, rtol=1e-11, atol=1e-13 * np.abs(direct).max())


def test_split_and_fold() -> None:
    assert split_delay(0.3, 0.1) == (3, 0.0)  # float noise: 0.3 / 0.1 = 2.9999999999999996
    M, phi = split_delay(0.35, 0.1)
    assert M == 3 and abs(phi - 0.5) < 1e-12
    ws = 2 * np.pi * 10.0
    assert abs(folded_frequency(2 * np.pi * 10.6, 0.1) - 2 * np.pi * 0.6) < 1e-12
    assert abs(folded_frequency(ws * 3 + 0.2, 0.1) - 0.2) < 1e-9


# ---------------------------------------------------------------- latency and margins
J, DT = 100.0, 0.1
KP, KD = 4.0, 60.0  # PD on theta: u = -(KP + KD (1 - z^-1)/DT) theta


def _pd() -> ct.StateSpace:
    # K(z) = KP + KD (z - 1) / (DT z): state x_k = theta_{k-1}
    return ct.ss(
        [[0.0]], [[1.0]], [[-KD / DT]], [[KP + KD / DT]], DT, inputs=["theta"], outputs=["T"]
    )


def _rigid() -> ct.StateSpace:
    return ct.ss(
        [[0, 1.0], [0, 0]], [[0], [1 / J]], [[1.0, 0]], [[0.0]], inputs=["T"], outputs=["theta"]
    )


def _closed_form_loop(w: np.ndarray, delay: float) -> np.ndarray:
    """``L = K(z) H(z)`` from the pulse response of ``1/(J s^2)`` held over ``[D, D + T)``:
    ``y_{M+1} = (1 - phi)^2 T^2 / 2J``, ``y_k = T^2 (k - M - phi - 1/2) / J`` after, summed in
    closed form (``x = 1/z``: ``sum n x^n = x / (1 - x)^2``)."""
    M, phi = split_delay(delay, DT)
    x = np.exp(-1j * w * DT)
    H = (
        (DT * DT / J)
        * x ** (M + 1)
        * ((1 - phi) ** 2 / 2 + x * (x / (1 - x) ** 2 + (1.5 - phi) / (1 - x)))
    )
    K = KP + KD * (1 - x) / DT
    return K * H


def _closed_form_margins(delay: float) -> tuple[float, float, float]:
    """(crossover rad/s, PM deg, delay margin s) of the closed form, by root finding."""
    g = lambda w: abs(_closed_form_loop(np.array([w]), delay)[0]) - 1.0  # noqa: E731
    wc = brentq(g, 1e-3, 3.0, xtol=1e-15, rtol=1e-15)
    ph = np.angle(_closed_form_loop(np.array([wc]), delay)[0])
    pm = np.degrees(ph + np.pi) % 360.0
    return wc, pm, np.radians(pm) / wc


@pytest.mark.parametrize("latency", [0.0, 0.3, 0.35])
def test_sensor_latency_in_margins(latency: float) -> None:
    # The analysed loop (continuous plant sampled by FeedbackLoop with the latency) against the
    # closed-form modified z-transform: PM and delay margin to 1e-9 (root-finding accuracy).
    loop = FeedbackLoop(_rigid(), _pd(), sensor_delays={"theta": latency})
    cm = analyse_loop(loop).at(LoopPoint.INPUT).channels[0].classical
    wc, pm, dm = _closed_form_margins(latency)
    assert abs(cm.phase_margin_omega - wc) <= 1e-9 * wc
    assert abs(cm.phase_margin_deg - pm) <= 1e-9 * pm
    assert abs(cm.delay_margin - dm) <= 1e-9 * dm


def test_latency_reduces_pm_by_omega_c_tau() -> None:
    # A whole number of samples (0.3 s = 3 periods) is z^-3: the gain is unchanged and the
    # phase drops by omega_c tau exactly, so PM falls by omega_c 0.3 rad and the delay margin
    # by 0.3 s, to 1e-9. A fractional latency (0.35 s) changes the sampled plant itself (the
    # modified z-transform; the aliases of P e^{-s tau} do not all turn by omega tau): the
    # drop then differs from omega_c tau by the aliasing term, measured here as < 1e-3 deg
    # (the PD crossover is 0.2 rad/s, 1/300 of the sampling rate) and the exact value is the
    # closed form of test_sensor_latency_in_margins.
    def margins(latency: float):  # noqa: ANN202
        loop = FeedbackLoop(_rigid(), _pd(), sensor_delays={"theta": latency})
        return analyse_loop(loop).at(LoopPoint.INPUT).channels[0].classical

    m0, m3, m35 = margins(0.0), margins(0.3), margins(0.35)
    wc = m0.phase_margin_omega
    assert abs(m3.phase_margin_omega - wc) <= 1e-9 * wc
    assert abs((m0.phase_margin_deg - m3.phase_margin_deg) - np.degrees(wc * 0.3)) <= 1e-9
    assert abs((m0.delay_margin - m3.delay_margin) - 0.3) <= 1e-9
    drop = m0.phase_margin_deg - m35.phase_margin_deg
    assert abs(drop - np.degrees(wc * 0.35)) < 1e-3
    assert abs((m0.delay_margin - m35.delay_margin) - 0.35) < 1e-3
    # the same latency as an actuation delay gives the same SISO loop
    act = analyse_loop(FeedbackLoop(_rigid(), _pd(), delay=0.35)).at(LoopPoint.INPUT)
    assert abs(act.channels[0].classical.phase_margin_deg - m35.phase_margin_deg) <= 1e-9


def test_discrete_plant_needs_whole_sample_delays() -> None:
    from acs.errors import AcsInputError

    Pd = ct.sample_system(_rigid(), DT, method="zoh")
    with pytest.raises(AcsInputError, match="multiple of the period"):
        FeedbackLoop(Pd, _pd(), sensor_delays={"theta": 0.35})
    with pytest.raises(AcsInputError, match="not a loop sensor"):
        FeedbackLoop(_rigid(), _pd(), sensor_delays={"omega": 0.1})
