"""LQG compensator: the StateSpace equals the estimator + regulator algorithm; closed loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

from acs.design.kalman import Gyro, ProcessNoise, Sensors, StarTracker, design_estimator
from acs.design.lqg import (
    LqrWeights,
    closed_loop_matrix,
    design_regulator,
    lqg_compensator,
    theta_selector,
    weights,
)
from acs.design.synthesis_model import sample

DEG = math.pi / 180
SENSORS = Sensors(
    star_tracker=StarTracker(noise=(3 * DEG / 3600,) * 3),
    gyro=Gyro(arw=0.005 * DEG / 60, rrw=1e-8, estimate_bias=True),
)
W = LqrWeights(
    theta_max=(0.36 * DEG,) * 3,
    omega_max=(0.09 * DEG,) * 3,
    torque_max=(0.2,) * 3,
    elastic_energy_max=1e-3,
    integral_time=300.0,
)


@pytest.mark.parametrize("delay", [0.0, 0.02, 0.1])
def test_compensator_equals_the_algorithm(seed_plant_small, delay: float) -> None:  # noqa: ANN001
    p = seed_plant_small
    sp = sample(p, dt=0.1, delay=delay)
    est = design_estimator(p, sp, sensors=SENSORS, noise=ProcessNoise(torque=(1e-3,) * 3))
    reg = design_regulator(p, sp, W)
    comp = lqg_compensator(reg, est, dt=0.1, C_theta=theta_selector(p), J_ff=p.J)
    A, B, C, D = (np.asarray(M) for M in (comp.A, comp.B, comp.C, comp.D))
    rng = np.random.default_rng(0)
    xc = np.zeros(A.shape[0])
    xh = np.zeros(est.ne)
    u_prev = np.zeros(3)
    xi = np.zeros(3)
    Cth = theta_selector(p)
    npl = est.n_plant
    for _ in range(50):
        y = 1e-4 * rng.normal(size=6)
        a = 1e-5 * rng.normal(size=3)
        u_ss = C @ xc + D @ np.r_[y, a]
        xc = A @ xc + B @ np.r_[y, a]
        # the algorithm of acs.design.lqg, written out
        xp = xh + est.M @ (y - est.C @ xh)
        u = -reg.Kx @ xp[:npl] - reg.KI @ xi + p.J @ a
        if delay > 0:
            u = u - reg.Ku @ u_prev
        xh = est.Phi @ xp + est.G0 @ u + est.G1 @ u_prev + est.Ga @ a
        xi = xi + 0.1 * Cth @ xp[:npl]
        u_prev = u
        # same linear map, rounding only
        assert u_ss == pytest.approx(u, rel=1e-9, abs=1e-15)
    assert list(comp.input_labels) == list(est.measurement_names) + [
        "alpha_ref_x",
        "alpha_ref_y",
        "alpha_ref_z",
    ]
    assert comp.dt == 0.1


def test_closed_loop_schur_and_regulator_residual(seed_plant) -> None:  # noqa: ANN001
    sp = sample(seed_plant, dt=0.1, delay=0.02)
    est = design_estimator(
        seed_plant, sp, sensors=SENSORS, noise=ProcessNoise(torque=(1e-3,) * 3, modal=1e-4)
    )
    reg = design_regulator(seed_plant, sp, W)
    assert reg.lqr.residual < 1e-12 and est.residual < 1e-10
    comp = lqg_compensator(reg, est, dt=0.1, C_theta=theta_selector(seed_plant))
    Acl = closed_loop_matrix(sp, comp, measurement=est.measurement_names)
    ev = np.linalg.eigvals(Acl)
    assert np.max(np.abs(ev)) < 1.0
    # Separation: closed-loop poles = regulator poles U estimator poles U 3 poles at 0 (the
    # plant's delayed command duplicates the compensator's own copy); 1e-6 on |z|.
    expected = np.r_[reg.lqr.poles, est.poles(), np.zeros(3)]
    assert np.sort(np.abs(ev)) == pytest.approx(np.sort(np.abs(expected)), abs=1e-6)


def test_weights_on_the_flexible_energy(seed_plant) -> None:  # noqa: ANN001
    Q, R = weights(seed_plant, W)
    assert np.linalg.eigvalsh(Q).min() >= -1e-9 * np.abs(Q).max()
    names = seed_plant.state_names
    i = names.index("antenna_q1")
    assert Q[i, i] > 0
    assert R == pytest.approx(np.diag([25.0] * 3))
    Q0, _ = weights(
        seed_plant, LqrWeights(theta_max=(1.0,) * 3, omega_max=(1.0,) * 3, torque_max=(1.0,) * 3)
    )
    assert Q0[i, i] == 0.0
