"""Small-amplitude agreement of the nonlinear closed loop with the linear closed loop.

Same PD law (static gain, so its discrete form is exact), untruncated linear model of the
seed satellite (all 27 modes + hinge) sampled with ZOH the way the simulator holds commands.
A rest-to-rest step of the attitude reference is the same as an initial error, so the linear
response is the free response of the sampled closed loop from ``theta(0) = -step``.
"""

from __future__ import annotations

import numpy as np
import pytest

from acs.hardware.controller import OMEGA_NAMES, THETA_NAMES, TORQUE_NAMES
from acs.model.attitude import IDENTITY, from_rotvec
from acs.verify.reference import HoldReference
from acs.verify.sampled import closed_loop, sample_plant
from acs.verify.scenario import InitialConditions, Scenario
from acs.verify.simulator import simulate_closed_loop
from tests.verify.conftest import pd

AXIS = np.array([1.0, 0.5, -0.3]) / np.linalg.norm([1.0, 0.5, -0.3])
DURATION = 60.0


def linear_step(sys, ctrl, step: np.ndarray, n: int, delay: float = 0.0) -> np.ndarray:  # noqa: ANN001
    """theta (n+1, 3) of the sampled linear loop after a reference step ``step`` (rad)."""
    P = sample_plant(
        sys, ctrl.dt, inputs=TORQUE_NAMES, outputs=THETA_NAMES + OMEGA_NAMES, delay=delay
    )
    cl = closed_loop(P, ctrl.ss)
    x = np.zeros(cl.nstates)
    states = list(cl.state_labels)
    for i, name in enumerate(THETA_NAMES):
        x[states.index(name)] = -step[i]
    A, C = np.asarray(cl.A), np.asarray(cl.C)
    out = np.zeros((n + 1, 3))
    for k in range(n + 1):
        out[k] = (C @ x)[:3]
        x = A @ x
    return out


def nonlinear_step(sc, ctrl, step: np.ndarray, delay: float = 0.0) -> np.ndarray:  # noqa: ANN001
    scn = Scenario(
        name="step",
        duration=DURATION,
        reference=HoldReference(q=from_rotvec(step)),
        initial=InitialConditions(quaternion=IDENTITY.copy()),
    )
    res = simulate_closed_loop(sc, scn, ctrl, delay=delay)
    return np.column_stack([res.column(n) for n in THETA_NAMES])


def disagreement(sc, sys, ctrl, angle_deg: float, delay: float = 0.0) -> float:  # noqa: ANN001
    step = np.deg2rad(angle_deg) * AXIS
    th_nl = nonlinear_step(sc, ctrl, step, delay)
    th_lin = linear_step(sys, ctrl, step, th_nl.shape[0] - 1, delay)
    peak = np.max(np.linalg.norm(th_lin, axis=1))
    return float(np.max(np.linalg.norm(th_nl - th_lin, axis=1)) / peak)


def test_small_step_agrees_within_one_percent(seed_sat, seed_inertia, seed_linear) -> None:
    """0.1 deg step: <= 1 % of the peak response (the acceptance bound). The measured
    disagreement is ~1e-4 (second-order terms ~ the angle in rad times the gyroscopic/
    kinematic coupling), so the bound has two orders of margin."""
    ctrl = pd(seed_inertia)
    d = disagreement(seed_sat, seed_linear, ctrl, 0.1)
    assert d <= 0.01
    assert d < 1e-3  # what we actually see; a regression indicator


def test_disagreement_grows_with_amplitude(seed_sat, seed_inertia, seed_linear) -> None:
    """The nonlinear terms (kinematics of finite rotations, gyroscopic and centrifugal
    coupling) grow with the amplitude: the relative disagreement grows roughly in proportion
    to the step angle (first-order growth of a second-order effect relative to the peak)."""
    ctrl = pd(seed_inertia)
    angles = (0.1, 1.0, 10.0, 30.0)
    d = [disagreement(seed_sat, seed_linear, ctrl, a) for a in angles]
    assert all(b > a for a, b in zip(d, d[1:], strict=False)), d
    # From 1 deg to 10 deg the relative error grows by well over 3x (it is ~linear in angle).
    assert d[2] / d[1] > 3.0, d
    assert d[3] > 0.01, d  # at 30 deg the linear model is no longer within the 1 % bound


@pytest.mark.parametrize("delay", [0.5, 1.0])
def test_delay_matches_sampled_linear_loop(
    seed_sat, seed_inertia, seed_linear, delay: float
) -> None:
    """The simulator's computational delay is the modified-z-transform model of
    :func:`acs.verify.sampled.sample_plant` (same 1 % bound as without delay)."""
    ctrl = pd(seed_inertia, bandwidth_hz=0.05)
    assert disagreement(seed_sat, seed_linear, ctrl, 0.1, delay=delay) <= 0.01
