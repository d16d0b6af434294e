"""The default open-loop step (``acs.sim.step``): from the highest kept mode and the drift
target, used when a scenario gives no ``integrator_step_s``; the slow test checks the target
on the seed satellite's free motion over 200 s."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg as sla

from acs.io.openloop_file import load_openloop
from acs.model.nonlinear import NonlinearPlant
from acs.sim.open_loop import OpenLoopRun, simulate_open_loop
from acs.sim.step import DEFAULT_DRIFT, DRIFT_CONSTANT, MAX_STEP, default_step, highest_mode
from tests.model.conftest_models import seed_sat, two_wing_sat
from tests.model.test_conservation import undamped


def test_highest_mode_is_the_coupled_models_top_frequency() -> None:
    """Oracle: the eigenvalues of the first-order AD linearisation (another route): its
    fastest pole's modulus is the top undamped frequency to within the damping's shift
    (zeta <= 0.5 %: 1e-4 relative)."""
    from acs.model.linearise import Method
    from acs.model.truncated_model import linear_model

    plant = NonlinearPlant(seed_sat())
    lin, _ = linear_model(seed_sat(), method=Method.AD)
    poles = sla.eigvals(np.asarray(lin.ss.A))
    assert highest_mode(plant) == pytest.approx(np.abs(poles).max(), rel=1e-4)


def test_default_step_follows_the_rule() -> None:
    plant = NonlinearPlant(seed_sat())
    w = highest_mode(plant)
    h = default_step(plant)
    # h w = (tol / 2 / C)^(1/4): the documented rule, and below the old fixed 2.5 ms
    assert h * w == pytest.approx((0.5 * DEFAULT_DRIFT / DRIFT_CONSTANT) ** 0.25, rel=1e-12)
    assert h < MAX_STEP
    # 16x the tolerance: twice the step (fourth order)
    assert default_step(plant, drift=16 * DEFAULT_DRIFT) == pytest.approx(2 * h, rel=1e-12)
    # a slower structure (two_wing, 28 Hz top mode) keeps the old step; a rigid one too
    assert default_step(NonlinearPlant(two_wing_sat())) == MAX_STEP
    sc = seed_sat()
    rigid = dataclasses.replace(sc, appendages=())
    assert default_step(NonlinearPlant(rigid)) == MAX_STEP


def test_scenario_without_step_uses_the_default(tmp_path) -> None:  # noqa: ANN001
    sc = seed_sat()
    base = "schema_version = 1\nduration_s = 1.0\n"
    (tmp_path / "auto.toml").write_text(base)
    (tmp_path / "fixed.toml").write_text(base + "integrator_step_s = 0.002\n")
    _, run = load_openloop(tmp_path / "auto.toml").build(sc)
    assert run.step == default_step(NonlinearPlant(sc))
    _, run = load_openloop(tmp_path / "fixed.toml").build(sc)
    assert run.step == 0.002


@pytest.mark.slow
def test_default_step_meets_the_drift_target_over_200_s() -> None:
    """Bus + antenna + hinged panel (seed satellite, every mode kept, undamped, no orbit) in
    free motion from the conservation test's state, 200 s, output every 0.1 s (a
    relinearisation per sample): relative energy drift <= 1e-10 at the default step
    (0.60 ms; measured in docs/performance.md). About 10-15 min on this machine."""
    plant = NonlinearPlant(undamped(seed_sat()))
    L = plant.layout
    x0 = plant.initial_state(omega=np.deg2rad([0.5, 1.0, -0.5]), phi_dot={"panel": 0.01})
    x0[L.s.start + 1] = 0.01  # antenna mode 1
    x0[L.s.start + 1 + 12 + 1] = 0.01  # panel mode 2
    run = OpenLoopRun(x0=x0, duration=200.0, output_step=0.1, step=default_step(plant))
    res = simulate_open_loop(plant, run)
    drift = np.max(np.abs(res.energy - res.energy[0])) / res.energy[0]
    assert drift <= DEFAULT_DRIFT
