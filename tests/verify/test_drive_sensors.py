"""Hinge drive tracking (nadir scenario, gravity gradient on) and star-tracker latency."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from acs.hardware.actuators import ActuatorSet, SolarArrayDrive
from acs.hardware.sensors import SensorSuite, StarTracker
from acs.io.scenario_file import load_scenario
from acs.model.attitude import qconj, qmul, to_rotvec
from acs.verify.simulator import build_plant, locked_inertia, simulate_closed_loop
from tests.verify.conftest import SCENARIOS, pd


@pytest.fixture(scope="module")
def nadir(seed_sat):  # noqa: ANN201
    scn = load_scenario(SCENARIOS / "nadir_array_tracking.toml", orbit=seed_sat.orbit)
    scn = dataclasses.replace(scn, duration=60.0, sensors=None)
    plant, _ = build_plant(seed_sat, gravity_gradient=True, wheels=scn.actuators.wheels)
    return scn, pd(locked_inertia(plant, plant.initial_state()), feedforward=True)


def test_drive_tracks_orbit_rate_with_gravity_gradient(seed_sat, nadir) -> None:
    scn, ctrl = nadir
    res = simulate_closed_loop(seed_sat, scn, ctrl)
    phi, cmd = res.column("panel_phi"), res.column("panel_phi_cmd")
    n = seed_sat.orbit.mean_motion
    np.testing.assert_allclose(cmd, np.deg2rad(-20.0) + n * res.t, rtol=0, atol=1e-12)
    # Started on the command: the inner loop (kp 20 + spring 20 N m/rad) keeps the panel
    # within a few millidegrees of it while the bus holds nadir.
    assert np.max(np.abs(phi - cmd)) < np.deg2rad(0.01)
    assert np.max(np.abs(res.column("panel_M_e"))) <= 10.0
    assert res.metrics.drive_saturation_time == 0.0
    # Gravity gradient + LVLH: pointing held to the hundredth of a degree.
    assert res.metrics.bus.peak < np.deg2rad(0.01)
    # A drive too weak for the spring feedforward saturates, and it is reported.
    weak = ActuatorSet(
        torque=scn.actuators.torque,
        drives=(SolarArrayDrive(hinge="panel", torque_limit=0.5, kp=20.0),),
    )
    res_w = simulate_closed_loop(seed_sat, scn, ctrl, actuators=weak)
    assert res_w.metrics.drive_saturation_time > 30.0
    assert "drive_saturation" in [e.kind for e in res_w.events]
    assert np.max(np.abs(res_w.column("panel_M_e"))) <= 0.5 + 1e-12


def test_star_tracker_latency(seed_sat, nadir) -> None:
    """With latency = one sample (and no noise) the measured attitude is the true attitude
    of the previous sample exactly; with half a sample it is interpolated (nlerp) between
    integrator steps, to O((omega dt)^2)."""
    scn, ctrl = nadir
    scn = dataclasses.replace(scn, duration=10.0)
    for latency, tol in ((0.1, 1e-12), (0.05, 1e-9)):
        sens = SensorSuite(star_tracker=StarTracker(latency=latency))
        res = simulate_closed_loop(seed_sat, scn, ctrl, sensors=sens)
        q = res.columns("quat_")[:, :4]
        q_ref = res.columns("quat_ref_")
        t = res.t
        k = np.arange(2, t.size)
        # The true attitude at t - latency from the recorded samples (linear interpolation
        # of the quaternion, the same scheme) .
        s = latency / 0.1
        q_del = (1 - s) * q[k] + s * q[k - 1]
        q_del /= np.linalg.norm(q_del, axis=1)[:, None]
        expect = to_rotvec(qmul(qconj(q_ref[k]), q_del))
        meas = res.columns("meas_theta_")[k]
        np.testing.assert_allclose(meas, expect, rtol=0, atol=tol)
