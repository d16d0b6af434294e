"""A failing plant/integration or a bad controller output is reported with time and state;
the run never hangs (fixed-step integrator, bounded number of samples)."""

from __future__ import annotations

import time

import numpy as np
import pytest

from acs.hardware.controller import Command, DiscreteController, Measurement
from acs.model.attitude import IDENTITY, from_rotvec
from acs.verify.reference import HoldReference
from acs.verify.scenario import InitialConditions, Scenario
from acs.verify.simulator import SimulationFailure, simulate_closed_loop


class PositiveFeedback(DiscreteController):
    """Destabilising: pushes the attitude error further (a sign error in a design)."""

    def __init__(self, J: np.ndarray) -> None:
        super().__init__(dt=0.1, name="positive_feedback")
        self.J = J

    def reset(self) -> None:
        pass

    def step(self, measurement: Measurement, t: float) -> Command:
        return Command(torque=self.J @ (1.0 * measurement.theta + 2.0 * measurement.omega))


class NaNController(PositiveFeedback):
    def step(self, measurement: Measurement, t: float) -> Command:
        return Command(torque=np.array([0.0, np.nan, 0.0]) if t > 1.0 else np.zeros(3))


def scenario(duration: float) -> Scenario:
    return Scenario(
        name="unstable",
        duration=duration,
        reference=HoldReference(q=from_rotvec(np.deg2rad([0.1, 0.0, 0.0]))),
        initial=InitialConditions(quaternion=IDENTITY.copy()),
    )


def test_runaway_reported_with_time_and_state(seed_sat, seed_inertia) -> None:
    t0 = time.perf_counter()
    with pytest.raises(SimulationFailure) as info:
        simulate_closed_loop(seed_sat, scenario(600.0), PositiveFeedback(seed_inertia))
    exc = info.value
    assert 1.0 < exc.t < 600.0
    assert "body rate exceeds the rate limit 1 rad/s" in str(exc)
    assert f"t = {exc.t:.6g} s" in str(exc) and "omega_x" in exc.state
    assert time.perf_counter() - t0 < 60.0  # stops at the failure, not at the end


def test_invalid_controller_output(seed_sat, seed_inertia) -> None:
    with pytest.raises(
        SimulationFailure,
        match=r"t = 1.1 s: controller returned an invalid "
        r"torque command",
    ):
        simulate_closed_loop(seed_sat, scenario(5.0), NaNController(seed_inertia))
