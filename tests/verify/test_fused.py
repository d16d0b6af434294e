"""The fused loop of linear controllers (acs.verify.fused) reproduces the per-sample loop:
same trajectory to round-off, same relinearisations, same failures."""

from __future__ import annotations

import dataclasses

import control as ct
import numpy as np
import pytest

from acs.design.pid import pd_controller
from acs.hardware.actuators import ActuatorSet, IdealTorque
from acs.hardware.controller import LinearController
from acs.io.scenario_file import load_scenario
from acs.model.attitude import IDENTITY, from_rotvec
from acs.verify.reference import HoldReference
from acs.verify.scenario import InitialConditions, IntegratorSettings, Scenario
from acs.verify.simulator import (
    SimulationFailure,
    build_plant,
    locked_inertia,
    simulate_closed_loop,
)
from tests.verify.conftest import SCENARIOS

#: per column: |fused - per-sample| <= RTOL * (column peak) + ATOL (SI units). The two loops
#: do the same operations, but numpy's BLAS sums small products (controller, nlerp) in another
#: order than casadi: 1-ulp differences in O(1) states (quaternion, hinge angle, wheel
#: momentum) reach quantities that are tiny by cancellation (modal rates under the drive's
#: holding torque, ~7 N m) at ~1e-15 absolute and stay there (measured: no growth over 300 s);
#: commands are the controller gains times such differences (measured worst: 3e-12 relative).
RTOL = 1e-11
ATOL = 1e-14


def _pd(sc, scn, **kw):  # noqa: ANN001, ANN003, ANN202
    plant, _ = build_plant(sc, gravity_gradient=scn.gravity_gradient, wheels=scn.actuators.wheels)
    J = locked_inertia(plant, plant.initial_state())
    return pd_controller(J, bandwidth_hz=0.03, zeta=0.7, dt=0.1, feedforward=True, **kw)


def _filtered_pd(J: np.ndarray) -> LinearController:
    """PD through a first-order roll-off on every axis (controller states: A, B, C used)."""
    wn, z, wf = 2 * np.pi * 0.03, 0.7, 2 * np.pi * 0.5
    Kp, Kd = wn**2 * J, 2 * z * wn * J
    A = -wf * np.eye(3)
    B = wf * np.hstack([-Kp, -Kd])
    sys = ct.ss(A, B, np.eye(3), np.zeros((3, 6)), inputs=[f"theta_{a}" for a in "xyz"]
                + [f"omega_{a}" for a in "xyz"], outputs=["T_x", "T_y", "T_z"])  # fmt: skip
    return LinearController.from_continuous(sys, 0.1)


def _compare(a, b) -> None:  # noqa: ANN001
    assert a.names == b.names
    assert not a.info["fused_loop"] and b.info["fused_loop"]
    assert a.info["relinearisations"] == b.info["relinearisations"]
    peak = np.abs(a.data).max(axis=0)
    # The total momentum is a sum of terms of the wheel-momentum size (it is ~0 itself).
    H = [i for i, n in enumerate(a.names) if n in ("H_x", "H_y", "H_z")]
    h = [i for i, n in enumerate(a.names) if n.startswith("wheel") and n.endswith("_h")]
    if h:
        peak[H] = max(peak[H].max(), np.abs(a.data[:, h]).max())
    diff = np.abs(a.data - b.data)
    tol = RTOL * peak + ATOL
    worst = int(np.argmax((diff - tol).max(axis=0)))
    assert np.all(diff <= tol), (a.names[worst], diff[:, worst].max(), peak[worst])
    np.testing.assert_array_equal(a.column("torque_saturated"), b.column("torque_saturated"))
    np.testing.assert_array_equal(a.column("momentum_saturated"), b.column("momentum_saturated"))


@pytest.mark.parametrize(
    ("name", "duration", "delay"),
    [
        ("slew_30deg", 40.0, None),  # wheels + friction, relinearisations during the slew
        ("hold_disturbance", 30.0, 0.3),  # noise, 5 Hz star tracker, latency, split interval
        ("nadir_array_tracking", 30.0, None),  # gravity gradient, drive, latency
    ],
)
def test_fused_equals_per_sample(seed_sat, name, duration, delay) -> None:
    scn = load_scenario(SCENARIOS / f"{name}.toml", orbit=seed_sat.orbit)
    scn = dataclasses.replace(scn, duration=duration)
    if delay is not None:
        scn = dataclasses.replace(scn, delay=delay)
    if name == "slew_30deg":  # relinearise often, inside the chunks
        scn = dataclasses.replace(
            scn, integrator=dataclasses.replace(scn.integrator, relinearise_rate=0.002)
        )
    ctrl = _pd(seed_sat, scn)
    a = simulate_closed_loop(seed_sat, scn, ctrl, fused=False)
    b = simulate_closed_loop(seed_sat, scn, ctrl)
    if name == "slew_30deg":
        assert a.info["relinearisations"] > 3
    _compare(a, b)


def test_fused_cache_follows_the_hardware(seed_sat) -> None:
    """The chunk function is cached per configuration: a second run with another gyro scale
    factor and other wheel limits must not reuse the first one's numbers."""
    scn = load_scenario(SCENARIOS / "hold_disturbance.toml", orbit=seed_sat.orbit)
    scn = dataclasses.replace(scn, duration=5.0)
    ctrl = _pd(seed_sat, scn)
    first = simulate_closed_loop(seed_sat, scn, ctrl)
    gyro = dataclasses.replace(scn.sensors.gyro, scale_factor=np.array([3e-3, -2e-3, 1e-3]))
    wheels = dataclasses.replace(scn.actuators.wheels, torque_limit=0.2 * (1 + 1e-12))
    scn2 = dataclasses.replace(
        scn,
        sensors=dataclasses.replace(scn.sensors, gyro=gyro),
        actuators=dataclasses.replace(scn.actuators, torque=wheels),
    )
    a = simulate_closed_loop(seed_sat, scn2, ctrl, fused=False)
    b = simulate_closed_loop(seed_sat, scn2, ctrl)
    _compare(a, b)
    assert np.abs(b.columns("meas_omega_") - first.columns("meas_omega_")).max() > 0


def test_fused_dynamic_controller_ideal_torque_limit(seed_sat, seed_inertia) -> None:
    # Controller states, ideal torque with a limit that saturates, a full-sample delay.
    scn = Scenario(
        name="step",
        duration=20.0,
        reference=HoldReference(q=from_rotvec(np.deg2rad([2.0, -1.0, 0.5]))),
        initial=InitialConditions(quaternion=IDENTITY.copy()),
        integrator=IntegratorSettings(max_step=0.05),
    )
    act = ActuatorSet(torque=IdealTorque(torque_limit=0.02))
    for delay in (0.0, 1.0):
        ctrl = _filtered_pd(seed_inertia)
        a = simulate_closed_loop(seed_sat, scn, ctrl, actuators=act, delay=delay, fused=False)
        xa = ctrl.state
        b = simulate_closed_loop(seed_sat, scn, ctrl, actuators=act, delay=delay)
        assert a.column("torque_saturated").any()
        _compare(a, b)
        np.testing.assert_allclose(ctrl.state, xa, rtol=1e-12, atol=1e-15)


def test_fused_failure_same_time_and_message(seed_sat, seed_inertia) -> None:
    scn = Scenario(
        name="unstable",
        duration=600.0,
        reference=HoldReference(q=from_rotvec(np.deg2rad([0.1, 0.0, 0.0]))),
        initial=InitialConditions(quaternion=IDENTITY.copy()),
    )
    sys = ct.ss(np.zeros((0, 0)), np.zeros((0, 6)), np.zeros((3, 0)),
                np.hstack([seed_inertia, 2.0 * seed_inertia]), dt=0.1,
                inputs=[f"theta_{a}" for a in "xyz"] + [f"omega_{a}" for a in "xyz"],
                outputs=["T_x", "T_y", "T_z"])  # fmt: skip
    errors = []
    for fused in (False, True):
        with pytest.raises(SimulationFailure) as info:
            simulate_closed_loop(seed_sat, scn, LinearController(sys), fused=fused)
        errors.append(info.value)
    assert "body rate exceeds the rate limit" in str(errors[0])
    assert errors[0].t == errors[1].t
    assert errors[0].state.keys() == errors[1].state.keys()
    for k, v in errors[0].state.items():
        assert errors[1].state[k] == pytest.approx(v, rel=1e-9)


@pytest.mark.slow
def test_fused_compiled_equals_per_sample(seed_sat) -> None:
    """The C-compiled chunk function (first build ~30 s, then cached) against the per-sample
    loop with the compiled interval."""
    scn = load_scenario(SCENARIOS / "hold_disturbance.toml", orbit=seed_sat.orbit)
    scn = dataclasses.replace(
        scn, duration=20.0, integrator=dataclasses.replace(scn.integrator, compile=True)
    )
    ctrl = _pd(seed_sat, scn)
    a = simulate_closed_loop(seed_sat, scn, ctrl, fused=False)
    b = simulate_closed_loop(seed_sat, scn, ctrl)
    assert a.info["compiled_interval"] and b.info["compiled_interval"]
    _compare(a, b)
