"""Sampling and computational delay in the linear analysis of the sampled loop.

Known case: with a one-sample delay ``z^-1`` the loop gain keeps its magnitude and loses
phase ``omega dt`` at every frequency, so the crossover is unchanged and the phase margin
drops by exactly ``omega_c dt``. The simulator's delay is checked against the same sampled
model in the time domain in ``test_linear_agreement.py``.
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from acs.errors import AcsInputError
from acs.hardware.controller import OMEGA_NAMES, THETA_NAMES, TORQUE_NAMES
from acs.verify.sampled import closed_loop, crossover, loop_gain_at_input, sample_plant
from tests.verify.conftest import pd

DT = 0.1
Y = THETA_NAMES + OMEGA_NAMES


def rigid_body(J: np.ndarray) -> ct.StateSpace:
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [np.zeros((3, 6))]])
    B = np.vstack([np.zeros((3, 3)), np.linalg.inv(J)])
    return ct.ss(
        A,
        B,
        np.eye(6),
        np.zeros((6, 3)),
        inputs=list(TORQUE_NAMES),
        outputs=list(Y),
        states=list(Y),
        name="rigid",
    )


def margins(sys: ct.StateSpace, ctrl, delay: float):  # noqa: ANN001, ANN201
    return crossover(
        sample_plant(sys, DT, inputs=TORQUE_NAMES, outputs=Y, delay=delay), ctrl.ss, "T_x"
    )


@pytest.mark.parametrize("bandwidth_hz", [0.03, 0.3])
def test_one_sample_delay_costs_omega_c_dt_rigid(bandwidth_hz: float) -> None:
    J = np.diag([900.0, 850.0, 700.0])
    ctrl = pd(J, bandwidth_hz=bandwidth_hz, dt=DT)
    m0, m1 = margins(rigid_body(J), ctrl, 0.0), margins(rigid_body(J), ctrl, 1.0)
    # |z^-1| = 1: same crossover to the bisection tolerance.
    assert m1.omega_c == pytest.approx(m0.omega_c, rel=1e-9)
    # Exact identity (round-off only).
    assert m0.phase_margin - m1.phase_margin == pytest.approx(m0.omega_c * DT, abs=1e-9)
    # Sanity: a PD with zeta = 0.7 has ~60+ deg of margin without delay at low bandwidth.
    if bandwidth_hz < 0.1:
        assert np.rad2deg(m0.phase_margin) > 60.0


def test_one_sample_delay_costs_omega_c_dt_flexible(seed_inertia, seed_linear) -> None:
    """The same identity on the full flexible model (all modes, loop broken at T_x with the
    y and z loops closed)."""
    ctrl = pd(seed_inertia, bandwidth_hz=0.05, dt=DT)
    m0, m1 = margins(seed_linear, ctrl, 0.0), margins(seed_linear, ctrl, 1.0)
    assert m1.omega_c == pytest.approx(m0.omega_c, rel=1e-6)
    # 1e-6 rad: the two crossovers come from separate bisections (rel 1e-6 in omega_c).
    assert m0.phase_margin - m1.phase_margin == pytest.approx(m0.omega_c * DT, abs=1e-6)


@pytest.mark.parametrize("bandwidth_hz", [0.03, 0.3])
def test_fractional_delay_costs_about_d_omega_c_dt(bandwidth_hz: float) -> None:
    """Half a sample of delay costs ~0.5 omega_c dt. Not exact for a sampled-data loop
    (the modified z-transform is not e^{-j omega tau}): measured 0.5 % off at
    omega_c dt = 0.03 and 3 % off at omega_c dt = 0.29, hence the 5 % bound."""
    J = np.diag([900.0, 850.0, 700.0])
    ctrl = pd(J, bandwidth_hz=bandwidth_hz, dt=DT)
    m0, mh = margins(rigid_body(J), ctrl, 0.0), margins(rigid_body(J), ctrl, 0.5)
    assert m0.phase_margin - mh.phase_margin == pytest.approx(0.5 * m0.omega_c * DT, rel=0.05)


def test_delay_model_is_pure_delay_at_one_sample() -> None:
    """``delay = 1``: the sampled plant equals the ZOH plant followed by ``z^-1``."""
    J = np.diag([900.0, 850.0, 700.0])
    sys = rigid_body(J)
    P0 = sample_plant(sys, DT, inputs=TORQUE_NAMES, outputs=Y)
    P1 = sample_plant(sys, DT, inputs=TORQUE_NAMES, outputs=Y, delay=1.0)
    z = np.exp(1j * np.array([0.01, 0.3, 3.0]) * DT)
    np.testing.assert_allclose(P1(z), P0(z) / z, rtol=1e-10, atol=1e-14)


def test_closed_loop_and_bad_input() -> None:
    J = np.diag([900.0, 850.0, 700.0])
    ctrl = pd(J, bandwidth_hz=0.03, dt=DT)
    P = sample_plant(rigid_body(J), DT, inputs=TORQUE_NAMES, outputs=Y)
    cl = closed_loop(P, ctrl.ss)
    assert np.max(np.abs(np.linalg.eigvals(cl.A))) < 1.0  # Schur stable
    with pytest.raises(AcsInputError, match="delay"):
        sample_plant(rigid_body(J), DT, inputs=TORQUE_NAMES, outputs=Y, delay=1.5)
    with pytest.raises(AcsInputError, match="sample period"):
        sample_plant(rigid_body(J), -0.1, inputs=TORQUE_NAMES, outputs=Y)
    with pytest.raises(AcsInputError, match="sample periods differ"):
        closed_loop(P, pd(J, dt=0.2).ss)


def test_loop_gain_is_the_direct_loop_at_a_time_formula() -> None:
    """``loop_gain_at_input`` (the analysis package's FeedbackLoop, modal evaluation) equals
    the loop-at-a-time formula ``l_i = L_ii - L_ir (I + L_rr)^-1 L_ri`` on ``L = -K P``
    evaluated by direct solves of ``C (zI - A)^-1 B + D`` (a second formulation). 1e-12
    relative: measured ~1e-15 (round-off of two different factorisations)."""
    J = np.array([[900.0, 20.0, -10.0], [20.0, 850.0, 5.0], [-10.0, 5.0, 700.0]])
    ctrl = pd(J, bandwidth_hz=0.1, dt=DT)
    P = sample_plant(rigid_body(J), DT, inputs=TORQUE_NAMES, outputs=Y, delay=0.4)
    w = np.geomspace(1e-3, 0.99 * np.pi / DT, 60)
    z = np.exp(1j * w * DT)

    def resp(s: ct.StateSpace) -> np.ndarray:
        A, B, C, D = (np.asarray(m, complex) for m in (s.A, s.B, s.C, s.D))
        if A.shape[0] == 0:
            return np.repeat(D[None], z.size, axis=0)
        return np.stack([C @ np.linalg.solve(zk * np.eye(A.shape[0]) - A, B) + D for zk in z])

    L = -resp(ctrl.ss) @ resp(P)
    for i in range(3):
        r = [j for j in range(3) if j != i]
        want = np.array(
            [
                Lk[i, i] - Lk[i, r] @ np.linalg.solve(np.eye(2) + Lk[np.ix_(r, r)], Lk[r, i])
                for Lk in L
            ]
        )
        got = loop_gain_at_input(P, ctrl.ss, TORQUE_NAMES[i], w)
        assert np.max(np.abs(got - want) / np.abs(want)) < 1e-12
