"""The engine's integrators agree with scipy's solve_ivp on the same closed loop."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from acs.io.scenario_file import load_scenario
from acs.sim.integrator import IntegrationMethod
from acs.verify.scenario import IntegratorSettings
from acs.verify.simulator import build_plant, locked_inertia, simulate_closed_loop
from tests.verify.conftest import SCENARIOS, pd


@pytest.fixture(scope="module")
def fast_slew(seed_sat):  # noqa: ANN201
    """A 30 deg slew squeezed into 4 s (peak rate ~15 deg/s): large rates, strong coupling,
    wheels with friction, fully nonlinear; 4 s keeps the solve_ivp reference quick."""
    scn = load_scenario(SCENARIOS / "slew_30deg.toml", orbit=seed_sat.orbit)
    ref = dataclasses.replace(scn.reference, start=0.0, duration=4.0)
    wheels = dataclasses.replace(scn.actuators.wheels, torque_limit=100.0, momentum_limit=1e3)
    act = dataclasses.replace(scn.actuators, torque=wheels)
    scn = dataclasses.replace(scn, duration=4.0, reference=ref, actuators=act)
    plant, _ = build_plant(seed_sat, gravity_gradient=False, wheels=wheels)
    return scn, pd(locked_inertia(plant, plant.initial_state()), feedforward=True)


def run(sc, scn, ctrl, **kw):  # noqa: ANN001, ANN003, ANN201
    res = simulate_closed_loop(
        sc, dataclasses.replace(scn, integrator=IntegratorSettings(**kw)), ctrl
    )
    return np.column_stack([res.columns("theta_"), res.columns("antenna_q")])


def test_etd_schemes_against_dop853(seed_sat, fast_slew) -> None:
    """Agile case (peak 15 deg/s). With one step per 0.1 s sample the step is far beyond
    1/omega_max of the highest mode (~1.2 ms): the exponential schemes then converge only
    once h omega_max ~ 1 (order reduction, the stiff part of N = f - L x changes within a
    step), and the error is set by how fast the motion changes. Measured pointing errors:
    ETDRK4 2.1e-6 rad (0.1 s), 3.1e-10 (3 ms); ETD2RK 7.8e-6 and 1.1e-8. For the 90 s slew of
    the bundled scenario (peak 0.67 deg/s) ETDRK4 at 0.1 s is within 4e-10 rad."""
    scn, ctrl = fast_slew
    tight = run(
        seed_sat,
        scn,
        ctrl,
        method=IntegrationMethod.SOLVE_IVP,
        scipy_method="DOP853",
        rtol=1e-10,
        atol=1e-12,
    )

    # (Radau at the same tolerance agrees with this reference to 1e-13 rad: checked once,
    # too slow for the default run.)
    def err(**kw) -> float:  # noqa: ANN003
        return float(np.max(np.abs(run(seed_sat, scn, ctrl, **kw) - tight)[:, :3]))

    assert np.max(np.abs(tight[:, :3])) > 0.015  # the pointing error itself peaks ~1 deg
    assert err() < 1e-5
    assert err(max_step=0.003) < 3e-9
    assert err(method=IntegrationMethod.ETD2RK) < 3e-5
    assert err(method=IntegrationMethod.ETD2RK, max_step=0.003) < 1e-7


@pytest.mark.slow
def test_compiled_interval_matches(seed_sat, fast_slew) -> None:
    """The C-compiled interval function gives the same numbers (first build ~20 s)."""
    scn, ctrl = fast_slew
    np.testing.assert_allclose(
        run(seed_sat, scn, ctrl, compile=True), run(seed_sat, scn, ctrl), rtol=0, atol=1e-13
    )
