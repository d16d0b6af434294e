"""Actuators, sensors, references, metrics and the integrator, against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from acs.errors import AcsInputError
from acs.hardware.actuators import ReactionWheels, pyramid_axes
from acs.hardware.sensors import Gyro, SensorModel, SensorSuite, StarTracker
from acs.model.attitude import from_rotvec, qconj, qmul, to_rotvec
from acs.sim.etd import phi_functions, phi_functions_fast
from acs.sim.integrator import interval_segments
from acs.verify.metrics import pointing_stats
from acs.verify.reference import HingeProfile, LvlhReference, SlewProfile, SlewReference


def wheels(**kw) -> ReactionWheels:  # noqa: ANN003
    return ReactionWheels(
        axes=pyramid_axes(4), J_spin=np.full(4, 0.05), torque_limit=0.2, momentum_limit=10.0, **kw
    )


def test_pyramid_allocation_and_null_space() -> None:
    w = wheels(null_gain=0.1, bias_momentum=np.array([1.0, -1.0, 1.0, -1.0]))
    A = w.axes
    np.testing.assert_allclose(np.linalg.norm(A, axis=0), 1.0)
    np.testing.assert_allclose(A @ A.T, 4 / 3 * np.eye(3), atol=1e-4)  # equal capacity
    T = np.array([0.01, -0.02, 0.03])
    tau = w.allocate(T, h=np.zeros(4))
    # Reaction on the bus -A tau equals the demand; the momentum-management part is in the
    # null space (produces no body torque) and drives h towards the bias.
    np.testing.assert_allclose(-A @ tau, T, atol=1e-15)
    tau0 = w.allocate(np.zeros(3), h=np.zeros(4))
    np.testing.assert_allclose(A @ tau0, 0.0, atol=1e-15)
    assert tau0 @ w.bias_momentum > 0


def test_torque_limit_keeps_direction_and_momentum_limit() -> None:
    w = wheels()
    tau = np.array([0.4, -0.1, 0.2, 0.0])
    lim, ts, ms = w.limit(tau, h=np.zeros(4))
    assert ts and not ms
    assert np.max(np.abs(lim)) == pytest.approx(0.2)
    np.testing.assert_allclose(lim / np.linalg.norm(lim), tau / np.linalg.norm(tau))
    h = np.array([10.0, 0.0, -10.0, 0.0])  # wheels 1 and 3 at their limits
    lim, ts, ms = w.limit(np.array([0.1, 0.1, 0.1, 0.1]), h)
    assert ms and not ts
    np.testing.assert_allclose(lim, [0.0, 0.1, 0.1, 0.1])  # wheel 3 may still slow down
    with pytest.raises(AcsInputError, match="span 3-D"):
        ReactionWheels(
            axes=np.array([[1.0, 0, 0], [1.0, 0, 0], [0, 1.0, 0]]).T,
            J_spin=np.full(3, 0.05),
            torque_limit=0.1,
            momentum_limit=1.0,
        )


def test_gyro_noise_statistics_and_determinism() -> None:
    dt, n = 0.1, 20000
    arw = np.deg2rad(0.1) / 60.0  # 0.1 deg/sqrt(h)
    gy = Gyro(arw=arw, bias=np.array([1e-5, 0.0, 0.0]), scale_factor=np.array([1e-3, 0, 0]))
    m = SensorModel(SensorSuite(gyro=gy), dt=dt, n_samples=n, n_hinges=0, seed=7)
    omega = np.array([0.01, 0.0, 0.0])
    out = np.array([m.gyro(k, omega) for k in range(n)])
    err = out - omega
    # Rate noise 1-sigma arw / sqrt(dt); 20000 samples: the estimate is good to ~1 %.
    assert np.std(err[:, 1]) == pytest.approx(arw / np.sqrt(dt), rel=0.03)
    assert np.mean(err[:, 0]) == pytest.approx(1e-5 + 1e-3 * 0.01, abs=3 * arw / np.sqrt(dt * n))
    m2 = SensorModel(SensorSuite(gyro=gy), dt=dt, n_samples=n, n_hinges=0, seed=7)
    assert np.array_equal(out, np.array([m2.gyro(k, omega) for k in range(n)]))


def test_star_tracker_rate_hold_and_noise() -> None:
    st = StarTracker(noise=np.array([1e-5, 1e-5, 5e-5]), rate_hz=2.0)
    m = SensorModel(SensorSuite(star_tracker=st), dt=0.1, n_samples=100, n_hinges=0, seed=1)
    q = np.array([1.0, 0.0, 0.0, 0.0])
    outs = [m.star_tracker(k, q) for k in range(10)]
    assert [new for _, new in outs] == [True] + [False] * 4 + [True] + [False] * 4
    assert np.array_equal(outs[0][0], outs[4][0]) and not np.array_equal(outs[0][0], outs[5][0])
    with pytest.raises(AcsInputError, match="must divide the controller rate"):
        SensorModel(
            SensorSuite(star_tracker=StarTracker(rate_hz=3.0)),
            dt=0.1,
            n_samples=10,
            n_hinges=0,
            seed=0,
        )


def test_slew_profiles_rest_to_rest() -> None:
    q0 = from_rotvec(np.array([0.1, 0.0, 0.0]))
    q1 = qmul(q0, from_rotvec(np.deg2rad(30.0) * np.array([0.0, 0.6, 0.8])))
    for prof in SlewProfile:
        ref = SlewReference(q_start=q0, q_target=q1, start=2.0, duration=50.0, profile=prof)
        t = np.linspace(0.0, 60.0, 60001)
        s = ref.evaluate(t)
        np.testing.assert_allclose(s.q[0], q0, atol=1e-15)
        np.testing.assert_allclose(s.q[-1], q1, atol=1e-12)
        assert np.all(s.omega[[0, -1]] == 0.0)
        # The rate integrates to the angle (trapezoid, 1 ms grid).
        ang = np.trapezoid(np.linalg.norm(s.omega, axis=1), t)
        assert ang == pytest.approx(np.deg2rad(30.0), rel=1e-6)
        # The acceleration is the derivative of the rate (central differences).
        d = np.gradient(s.omega[:, 1], t)
        inner = (t > 3) & (t < 51) & (np.abs(t - 27.0) > 0.01)
        np.testing.assert_allclose(d[inner], s.alpha[inner, 1], atol=1e-6)


def test_lvlh_reference_points_nadir(seed_sat) -> None:
    ref = LvlhReference(orbit=seed_sat.orbit)
    t = np.array([0.0, 600.0, 3000.0])
    s = ref.evaluate(t)
    R, _ = ref.orbit_state(t)
    from acs.model.attitude import rotate

    z_I = rotate(s.q, np.tile([0.0, 0.0, 1.0], (3, 1)))
    np.testing.assert_allclose(z_I, -R / np.linalg.norm(R, axis=1)[:, None], atol=1e-12)
    n = seed_sat.orbit.mean_motion
    # e = 0.001: the orbital rate h/r^2 varies by +-2e about the mean motion.
    np.testing.assert_allclose(s.omega[:, 1], -n, rtol=2.5e-3)
    # The attitude advances at the reference rate.
    dq = to_rotvec(
        qmul(qconj(ref.evaluate(np.array([100.0])).q), ref.evaluate(np.array([100.1])).q)
    )
    np.testing.assert_allclose(
        dq[0] / 0.1, ref.evaluate(np.array([100.05])).omega[0], rtol=1e-6, atol=1e-12
    )


def test_hinge_profile() -> None:
    p = HingeProfile(hinge="panel", angle0=0.1, rate=0.01, start=5.0, angle1=0.2)
    ang, rate = p.evaluate(np.array([0.0, 5.0, 10.0, 15.0, 20.0]))
    np.testing.assert_allclose(ang, [0.1, 0.1, 0.15, 0.2, 0.2])
    np.testing.assert_allclose(rate, [0.0, 0.01, 0.01, 0.0, 0.0])


def test_pointing_stats_ape_rpe() -> None:
    t = np.arange(0.0, 40.0, 0.1)
    e = np.zeros((t.size, 3))
    e[:, 0] = 1e-3 + 1e-4 * np.sin(np.pi * t)  # bias + 0.5 Hz jitter (peaks on samples)
    st = pointing_stats(t, e, start=0.0, rpe_window=10.0)
    assert st.ape == pytest.approx(1.1e-3, rel=1e-12)
    assert st.rpe == pytest.approx(1e-4, rel=1e-9)  # the jitter, without the bias
    assert st.ape_axis[1] == 0.0


def test_phi_functions_fast_and_segments() -> None:
    rng = np.random.default_rng(0)
    Z = rng.standard_normal((12, 12)) * 3.0
    Z[0, 1] = 500.0  # badly scaled: balancing matters
    for a, b in zip(phi_functions(Z), phi_functions_fast(Z), strict=True):
        np.testing.assert_allclose(b, a, rtol=1e-10, atol=1e-12 * np.max(np.abs(a)))
    segs = interval_segments(0.1, 0.25, 0.04)
    assert [(s.n, s.which) for s in segs] == [(1, 0), (2, 1)]
    assert sum(s.n * s.h for s in segs) == pytest.approx(0.1)
    assert [(s.n, s.which) for s in interval_segments(0.1, 1.0, 0.1)] == [(1, 0)]
