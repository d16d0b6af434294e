"""MPC on OSQP: explicit-gain equivalence, torque bounds, infeasibility, fallbacks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from acs.design.errors import DesignError
from acs.design.kalman import Gyro, ProcessNoise, Sensors, StarTracker, design_estimator
from acs.design.lqg import LqrWeights
from acs.design.mpc import MpcController, MpcSettings, design_mpc
from acs.design.mpc_qp import QpFormulation, StateBounds
from acs.design.synthesis_model import sample
from acs.errors import AcsInputError
from acs.hardware.controller import Measurement, measurement_names

DEG = math.pi / 180
SENSORS = Sensors(
    star_tracker=StarTracker(noise=(3 * DEG / 3600,) * 3), gyro=Gyro(arw=0.005 * DEG / 60)
)
W = LqrWeights(
    theta_max=(0.36 * DEG,) * 3,
    omega_max=(0.09 * DEG,) * 3,
    torque_max=(0.2,) * 3,
    elastic_energy_max=1e-3,
)
TIGHT = dict(eps_abs=1e-10, eps_rel=1e-10, max_iter=200000)


@pytest.fixture(scope="module")
def setup(seed_plant_small):  # noqa: ANN001, ANN201
    p = seed_plant_small
    sp = sample(p, dt=0.1, delay=0.02)
    est = design_estimator(p, sp, sensors=SENSORS, noise=ProcessNoise(torque=(1e-3,) * 3))
    return p, sp, est


def _fly(ctrl, sp, est, p, x0, steps, alpha=np.zeros(3), lin=None):  # noqa: ANN001, ANN202, B008
    names = list(p.state_names)
    iy = [names.index(s) for s in est.measurement_names]
    x = x0.copy()
    up = np.zeros(3)
    out = []
    if lin is not None:
        A, B, C, D = (np.asarray(M) for M in (lin.A, lin.B, lin.C, lin.D))
        xc = np.zeros(A.shape[0])
    for _ in range(steps):
        y = x[iy]
        u = ctrl.command(y, alpha, np.zeros(3))
        row = [u]
        if lin is not None:
            v = np.r_[y, alpha]
            row.append(C @ xc + D @ v)
            xc = A @ xc + B @ v
        out.append(row)
        x = sp.Phi @ x + sp.G0 @ u + sp.G1 @ up + sp.Ga @ alpha
        up = u
    return np.array(out), x


@pytest.mark.parametrize("form", list(QpFormulation))
@pytest.mark.parametrize("alpha", [0.0, 2e-6])
def test_unconstrained_mpc_equals_explicit_gain(setup, form, alpha: float) -> None:  # noqa: ANN001
    p, sp, est = setup
    d = design_mpc(p, sp, est, W, MpcSettings(horizon=20, formulation=form, **TIGHT))
    # Terminal cost = DARE solution: the explicit gain is the LQR gain (rounding, 1e-9).
    assert d.K == pytest.approx(d.K_lqr, rel=1e-9, abs=1e-9 * np.abs(d.K_lqr).max())
    ctrl = MpcController(d)
    x0 = np.zeros(sp.n)
    x0[0:3] = [2e-5, -1e-5, 3e-5]  # small: no bound active
    res, _ = _fly(ctrl, sp, est, p, x0, 200, alpha=np.full(3, alpha), lin=d.linear_equivalent)
    u_mpc, u_lin = res[:, 0], res[:, 1]
    assert np.max(np.abs(u_lin)) < 0.2  # really unconstrained
    rel = np.max(np.abs(u_mpc - u_lin)) / np.max(np.abs(u_lin))
    # The acceptance: <= 1e-6 relative with OSQP at tight tolerance.
    assert rel <= 1e-6
    assert ctrl.stats["steps"] == 200 and not any(i.fallback for i in ctrl.log)


@pytest.mark.parametrize("form", list(QpFormulation))
def test_active_torque_bounds_hold_exactly_and_converge(setup, form) -> None:  # noqa: ANN001
    p, sp, est = setup
    T = (0.05, 0.08, 0.05)
    d = design_mpc(p, sp, est, W, MpcSettings(horizon=20, torque_max=T, formulation=form))
    ctrl = MpcController(d)
    x0 = np.zeros(sp.n)
    x0[0:3] = np.array([1.0, -0.5, 0.8]) * DEG
    res, x = _fly(ctrl, sp, est, p, x0, 1500)
    u = res[:, 0]
    assert np.all(np.abs(u) <= np.array(T))  # exactly: the command is clipped to the box
    assert np.sum(np.isclose(np.abs(u), T).any(axis=1)) > 20  # bounds really active
    assert np.max(np.abs(x[0:3])) < 1e-3 * DEG  # converged after 150 s
    assert not any(i.fallback for i in ctrl.log)


def test_hard_infeasible_state_bound_is_reported_not_raised(setup) -> None:  # noqa: ANN001
    p, sp, est = setup
    b = StateBounds(rate_max=(0.01 * DEG,) * 3, soft=False)
    d = design_mpc(p, sp, est, W, MpcSettings(horizon=10, torque_max=(0.05,) * 3, bounds=b))
    ctrl = MpcController(d)
    xi0 = np.zeros(d.model.na)
    xi0[3:6] = 0.5 * DEG  # 0.5 deg/s against a 0.01 deg/s bound and 0.05 N m: infeasible
    u, info = ctrl.solve_at(xi0)
    assert "infeasible" in info.status
    assert info.fallback == "explicit gain"
    assert np.all(np.isfinite(u)) and np.all(np.abs(u) <= 0.05)
    # In the loop: every step answers, statuses and fallbacks are counted.
    x0 = np.zeros(sp.n)
    x0[3:6] = 0.5 * DEG
    res, _ = _fly(ctrl, sp, est, p, x0, 30)
    assert np.all(np.isfinite(res))
    assert ctrl.stats["steps"] == 30
    assert sum(v for k, v in ctrl.stats.items() if k.startswith("fallback")) > 0
    assert "counts" in ctrl.summary()


def test_soft_state_bound_reports_violation(setup) -> None:  # noqa: ANN001
    p, sp, est = setup
    b = StateBounds(rate_max=(0.01 * DEG,) * 3, momentum_max=(5.0,) * 3, soft=True)
    d = design_mpc(p, sp, est, W, MpcSettings(horizon=10, torque_max=(0.05,) * 3, bounds=b))
    ctrl = MpcController(d)
    xi0 = np.zeros(d.model.na)
    xi0[3:6] = 0.5 * DEG
    u, info = ctrl.solve_at(xi0)
    assert info.fallback is None and info.slack_max > 0
    assert np.all(np.abs(u) <= 0.05)


def test_solver_exception_falls_back(setup, monkeypatch) -> None:  # noqa: ANN001
    p, sp, est = setup
    ctrl = MpcController(design_mpc(p, sp, est, W, MpcSettings(horizon=5)))

    def boom(*a, **k):  # noqa: ANN002, ANN003, ANN202
        raise RuntimeError("solver crashed")

    monkeypatch.setattr(ctrl._solver, "solve", boom)
    u = ctrl.command(np.zeros(6), np.zeros(3), np.zeros(3))
    assert np.all(np.isfinite(u)) and ctrl.log[-1].fallback == "explicit gain"
    assert "solver crashed" in ctrl.log[-1].status


def test_controller_interface_and_measured_wheel_momentum(setup) -> None:  # noqa: ANN001
    p, sp, est = setup
    A = np.eye(3)
    d = design_mpc(
        p,
        sp,
        est,
        W,
        MpcSettings(horizon=5, bounds=StateBounds(momentum_max=(1.0,) * 3)),
        wheel_axes=A,
    )
    ctrl = MpcController(d)
    names = measurement_names(p.hinge_names, 3)
    y = np.zeros(len(names))
    y[names.index("wheel2_h")] = 0.7
    m = Measurement(
        t=0.0,
        names=names,
        y=y,
        q_meas=np.r_[1.0, 0, 0, 0],
        omega_meas=np.zeros(3),
        q_ref=np.r_[1.0, 0, 0, 0],
        hinge_angle=np.zeros(len(p.hinge_names)),
    )
    ctrl.reset()
    cmd = ctrl.step(m, 0.0)
    assert cmd.torque.shape == (3,) and ctrl._h == pytest.approx([0.0, 0.7, 0.0])
    assert ctrl.ss is None and ctrl.linear_equivalent.dt == pytest.approx(0.1)
    with pytest.raises(AcsInputError, match="not measured"):
        ctrl.check_signals(("theta_x",), ("T_x",))


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        (dict(horizon=0), "horizon must be an integer >= 1"),
        (dict(horizon=-3), "horizon must be an integer >= 1"),
        (dict(horizon=2.5), "horizon must be an integer >= 1"),
        (dict(torque_max=(0.1, 0.0, 0.1)), "torque_max must be 3 numbers > 0"),
        (dict(eps_abs=0.0), "eps_abs must be > 0"),
    ],
)
def test_bad_settings(kw, match: str) -> None:  # noqa: ANN001
    with pytest.raises(DesignError, match=match):
        MpcSettings(**kw)


def test_mpc_rejects_integral_action(setup) -> None:  # noqa: ANN001
    p, sp, est = setup
    w = LqrWeights(
        theta_max=(1.0,) * 3, omega_max=(1.0,) * 3, torque_max=(1.0,) * 3, integral_time=100.0
    )
    with pytest.raises(DesignError, match="integral action"):
        design_mpc(p, sp, est, w, MpcSettings())
