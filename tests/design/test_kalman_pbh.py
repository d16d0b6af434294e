"""Steady-state Kalman estimator (python-control dlqe, convergence of the modal estimates)
and the PBH test (named losses, sampling-induced losses)."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest

from acs.design.kalman import Gyro, ProcessNoise, Sensors, StarTracker, design_estimator
from acs.design.pbh import Loss, pbh_losses, sampled_losses
from acs.design.synthesis_model import TORQUE, sample

ARCSEC = math.pi / 180 / 3600
SENSORS = Sensors(
    star_tracker=StarTracker(noise=(3 * ARCSEC, 3 * ARCSEC, 20 * ARCSEC)),
    gyro=Gyro(arw=0.005 * math.pi / 180 / 60),
)


def test_matches_python_control_dlqe(seed_plant) -> None:  # noqa: ANN001
    sp = sample(seed_plant, dt=0.1, delay=0.02)
    est = design_estimator(seed_plant, sp, sensors=SENSORS, noise=ProcessNoise(torque=(1e-3,) * 3))
    L, P, E = ct.dlqe(sp.Phi, sp.Gd, est.C, 1e-6 * np.eye(3), est.R)
    # Predictor gain L = Phi M; the same DARE. Agreement is limited by scipy's Schur solver
    # on this badly scaled, lightly damped plant (python-control's P leaves a relative
    # residual ~1e-5; ours is Newton-refined to ~1e-12): 1e-4 relative.
    assert sp.Phi @ est.M == pytest.approx(L, rel=1e-4, abs=1e-4 * np.abs(L).max())
    assert est.P == pytest.approx(P, rel=1e-4, abs=1e-4 * np.abs(P).max())
    assert est.residual < 1e-10
    assert est.residual <= _dare_residual(sp.Phi, est.C, est.Q, est.R, P)
    assert np.sort(np.abs(est.poles())) == pytest.approx(np.sort(np.abs(E)), abs=1e-6)
    assert np.max(np.abs(est.poles())) < 1.0


def _dare_residual(A, C, Q, R, P):  # noqa: ANN001, ANN202
    S = C @ P @ C.T + R
    terms = [A @ P @ A.T, P, A @ P @ C.T @ np.linalg.solve(S, C @ P @ A.T), Q]
    return np.linalg.norm(terms[0] - terms[1] - terms[2] + terms[3]) / max(
        np.linalg.norm(t) for t in terms
    )


def test_modal_states_are_estimated_from_attitude_and_rate(seed_plant) -> None:  # noqa: ANN001
    """Noise-free truth with an initial modal deflection: the estimate of every modal
    coordinate (never measured) converges to the truth."""
    sp = sample(seed_plant, dt=0.1)
    est = design_estimator(seed_plant, sp, sensors=SENSORS, noise=ProcessNoise(torque=(1e-3,) * 3))
    names = list(seed_plant.state_names)
    modal = [i for i, s in enumerate(names) if "_q" in s]
    rng = np.random.default_rng(3)
    x = np.zeros(sp.n)
    x[modal] = 1e-3 * rng.normal(size=len(modal))
    xh = np.zeros(est.ne)
    iy = [names.index(s) for s in est.measurement_names]
    err0 = np.linalg.norm(x[modal])
    for _ in range(3000):  # 300 s
        y = x[iy]
        xp = xh + est.M @ (y - est.C @ xh)
        xh = est.Phi @ xp
        x = sp.Phi @ x
    # After 300 s the modal estimation error is far below the initial deflection (the
    # slowest estimator modes decay with ~20 s time constants).
    assert np.linalg.norm(xp[modal] - x[modal]) < 1e-3 * err0
    assert all(s.startswith(("theta_", "omega_")) for s in est.measurement_names)


def test_gyro_bias_states() -> None:
    s = Sensors(
        star_tracker=SENSORS.star_tracker, gyro=Gyro(arw=1e-6, rrw=1e-9, estimate_bias=True)
    )
    assert s.measurement_names()[3:6] == ("omega_x", "omega_y", "omega_z")
    with pytest.raises(Exception, match="rate random walk"):
        Gyro(arw=1e-6, rrw=0.0, estimate_bias=True)


def test_pbh_names_the_uncontrollable_and_unobservable_modes() -> None:
    # Two identical oscillators, same input, sum measured: the antisymmetric mode is lost.
    w = 2.0
    Ao = np.array([[0, 1], [-w * w, -0.02]])
    A = np.block([[Ao, np.zeros((2, 2))], [np.zeros((2, 2)), Ao]])
    B = np.array([[0], [1], [0], [1]])
    C = np.array([[1, 0, 1, 0]])
    names = ("left_q", "left_q_dot", "right_q", "right_q_dot")
    losses = pbh_losses(A, B, C, state_names=names)
    kinds = sorted(x.kind.value for x in losses)
    assert kinds == ["uncontrollable", "unobservable"]
    for x in losses:
        assert x.freq_hz == pytest.approx(w / (2 * math.pi), rel=1e-3)
        assert {"left_q", "right_q"} <= set(x.states) or {"left_q_dot", "right_q_dot"} <= set(
            x.states
        )
        assert x.stable and "mode at 0.3183 Hz" in x.describe()
    # A fully controllable/observable system has none.
    assert pbh_losses(Ao, [[0], [1]], [[1, 0]], state_names=("q", "q_dot")) == ()


def test_sampling_induced_loss_is_flagged() -> None:
    dt = 0.1
    w = 2 * math.pi / dt  # oscillator at the sample rate: a full period per sample
    A = np.array([[0, 1], [-w * w, 0.0]])
    B = np.array([[0.0], [1.0]])
    C = np.array([[1.0, 0.0]])
    import scipy.linalg as sla

    E = sla.expm(np.block([[A, B], [np.zeros((1, 3))]]) * dt)
    losses = sampled_losses(A, B, C, E[:2, :2], E[:2, 2:], state_names=("q", "q_dot"), dt=dt)
    # Phi = I and G = 0: neither controllable nor observable once sampled.
    assert sorted(x.kind.value for x in losses) == ["uncontrollable", "unobservable"]
    for x in losses:
        assert x.by_sampling and x.freq_hz == pytest.approx(10.0, rel=1e-9)
        assert "lost by sampling" in x.describe()
    assert pbh_losses(A, B, C, state_names=("q", "q_dot")) == ()


def test_two_wing_symmetric_modes_are_uncontrollable(two_wing_plant) -> None:  # noqa: ANN001
    p = two_wing_plant
    C, _ = p.output_matrix(("theta_x", "theta_y", "theta_z", "omega_x", "omega_y", "omega_z"))
    losses = pbh_losses(p.A, p.input_matrix(TORQUE), C, state_names=p.state_names)
    unc = [x for x in losses if x.kind is Loss.UNCONTROLLABLE]
    assert unc, "the mirror-symmetric wing modes cannot be excited by bus torque"
    for x in unc:
        wings = {s.split("_q")[0].split("_phi")[0] for s in x.states}
        assert wings == {"wing_plus_y", "wing_minus_y"}  # both wings, mirrored
