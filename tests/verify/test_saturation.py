"""Actuator saturation is hit, timed and reported — never silent."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from acs.hardware.actuators import ActuatorSet, IdealTorque, ReactionWheels, pyramid_axes
from acs.model.attitude import IDENTITY, from_rotvec
from acs.verify.reference import ConstantTorque, HoldReference
from acs.verify.scenario import Checks, InitialConditions, Scenario
from acs.verify.simulator import build_plant, locked_inertia, simulate_closed_loop
from tests.verify.conftest import pd

WHEELS = ReactionWheels(
    axes=pyramid_axes(4),
    J_spin=np.full(4, 0.05),
    torque_limit=0.2,
    momentum_limit=12.0,
    viscous=2e-5,
    coulomb=1e-3,
)


def step_scenario(angle_deg: float, duration: float, **kw) -> Scenario:  # noqa: ANN003
    return Scenario(
        name="step",
        duration=duration,
        reference=HoldReference(q=from_rotvec(np.deg2rad(angle_deg) * np.array([0.0, 0.0, 1.0]))),
        initial=InitialConditions(quaternion=IDENTITY.copy()),
        **kw,
    )


def test_aggressive_gain_hits_wheel_torque_limit(seed_sat) -> None:
    plant, _ = build_plant(seed_sat, gravity_gradient=False, wheels=WHEELS)
    J = locked_inertia(plant, plant.initial_state())
    scn = step_scenario(
        5.0,
        40.0,
        actuators=ActuatorSet(torque=WHEELS),
        checks=Checks(allow_torque_saturation=False),
    )
    # 0.25 Hz PD: Kp ~ 2.4e3 N m/rad -> ~200 N m demanded for a 5 deg error vs 0.33 N m the
    # pyramid can give about z.
    res = simulate_closed_loop(seed_sat, scn, pd(J, bandwidth_hz=0.25))
    m = res.metrics
    assert m.torque_saturation_first == pytest.approx(0.0)
    assert m.torque_saturation_time > 5.0  # saturated for a good part of the manoeuvre
    assert m.wheel_torque_peak == pytest.approx(WHEELS.torque_limit, rel=1e-12)
    tau_cmd = np.column_stack([res.column(f"wheel{i + 1}_tau_cmd") for i in range(4)])
    assert np.max(np.abs(tau_cmd)) <= WHEELS.torque_limit * (1 + 1e-12)  # the limit holds
    assert np.any(res.column("torque_saturated") == 1.0)
    kinds = [e.kind for e in res.events]
    assert "torque_saturation" in kinds
    assert any("torque limit reached" in w for w in res.warnings)
    assert not res.passed
    (check,) = res.checks
    assert check.name == "torque_saturation" and not check.passed
    # The same gain well inside the limits does not saturate.
    small = simulate_closed_loop(
        seed_sat,
        dataclasses.replace(
            scn,
            reference=HoldReference(q=from_rotvec(np.deg2rad(0.005) * np.array([0.0, 0.0, 1.0]))),
        ),
        pd(J, bandwidth_hz=0.25),
    )
    assert small.metrics.torque_saturation_time == 0.0 and small.passed


def test_momentum_saturation_reported(seed_sat) -> None:
    """A constant 0.05 N m disturbance about z fills the 2 N m s wheels: the 4-pyramid stores
    ``4 cos(54.74 deg) h_max = 4.62`` N m s about z (the pseudo-inverse shares it equally), so
    saturation is due at 92.4 s; reported, and the pointing is lost afterwards."""
    wheels = dataclasses.replace(WHEELS, momentum_limit=2.0)
    plant, _ = build_plant(seed_sat, gravity_gradient=False, wheels=wheels)
    J = locked_inertia(plant, plant.initial_state())
    scn = Scenario(
        name="hold",
        duration=140.0,
        actuators=ActuatorSet(torque=wheels),
        disturbances=(ConstantTorque(torque=np.array([0.0, 0.0, 0.05])),),
        checks=Checks(allow_momentum_saturation=False),
    )
    res = simulate_closed_loop(seed_sat, scn, pd(J))
    m = res.metrics
    assert m.momentum_saturation_first is not None
    t_sat = 4 * np.cos(np.deg2rad(54.7356)) * 2.0 / 0.05
    # +-1 s: the controller's small attitude lag and the friction torques shift it slightly.
    assert m.momentum_saturation_first == pytest.approx(t_sat, abs=1.0)
    assert m.momentum_saturation_time > 10.0
    assert m.wheel_momentum_peak == pytest.approx(2.0, rel=0.02)
    assert "momentum_saturation" in [e.kind for e in res.events]
    assert not res.passed
    # Pointing lost after saturation: the error keeps growing.
    err = res.column("pointing_error")
    assert err[-1] > 10 * err[int(m.momentum_saturation_first / 0.1)]


def test_ideal_torque_limit(seed_inertia, seed_sat) -> None:
    scn = step_scenario(2.0, 20.0, actuators=ActuatorSet(torque=IdealTorque(torque_limit=0.1)))
    res = simulate_closed_loop(seed_sat, scn, pd(seed_inertia, bandwidth_hz=0.1))
    assert np.max(np.abs(res.columns("T_act_"))) <= 0.1 + 1e-15
    assert res.metrics.torque_saturation_time > 1.0
    assert "torque_saturation" in [e.kind for e in res.events]
