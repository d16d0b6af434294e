"""The open-loop refresh gate (acs.sim.refresh) and the BLAS thread limit (acs.blas).

Oracles: a stiff plant (the seed satellite) must give the states of the thresholds-only run
bit for bit (the gate never applies); a non-stiff plant (hub + hinged rigid panel) run with
the gate must stay within a stated error of an independent integrator (scipy's DOP853 at
tight tolerances on the same right-hand side) while refreshing far less often.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from acs.blas import SMALL_ORDER, small_matrix_threads
from acs.io.model_file import load_model
from acs.io.openloop_file import load_openloop
from acs.model.nonlinear import NonlinearPlant
from acs.sim.etd import RelinPolicy
from acs.sim.open_loop import OpenLoopRun, simulate_open_loop
from acs.sim.plant_dynamics import plant_dynamics
from acs.sim.refresh import NonStiffRefresh, RefreshGate
from tests.model.conftest_models import seed_sat
from tests.model.test_conservation import undamped
from tests.sim.hub_panel import HubPanel, attitude_error, model_toml, scenario_toml


def hub_panel_run(folder: Path, duration: float, step: float):  # noqa: ANN201
    """The plant and run of tests/sim/hub_panel.py, through the model and scenario files."""
    c = HubPanel()
    model, scenario = folder / "hub_panel.toml", folder / "free.toml"
    model.write_text(model_toml(c), encoding="utf-8")
    scenario.write_text(scenario_toml(c, duration=duration), encoding="utf-8")
    plant, run = load_openloop(scenario).build(load_model(model))
    return plant, replace(run, step=step)


def test_stiff_plant_keeps_the_threshold_refreshes() -> None:
    plant = NonlinearPlant(undamped(seed_sat()))
    L = plant.layout
    x0 = plant.initial_state(omega=np.deg2rad([0.5, 1.0, -0.5]), phi_dot={"panel": 0.02})
    x0[L.s.start + 1] = 0.01
    run = OpenLoopRun(x0=x0, duration=2.0, output_step=0.1, step=0.0025)
    gated = simulate_open_loop(plant, run)
    plain = simulate_open_loop(plant, replace(run, refresh=None))
    assert gated.n_relinearisations == plain.n_relinearisations > 1  # refreshes did happen
    assert gated.n_refresh_skipped == 0
    np.testing.assert_array_equal(gated.x, plain.x)  # the same arithmetic, bit for bit


def test_non_stiff_plant_skips_refreshes_within_accuracy(tmp_path: Path) -> None:
    from scipy.integrate import solve_ivp

    plant, run = hub_panel_run(tmp_path, duration=100.0, step=0.02)
    gated = simulate_open_loop(plant, run)
    plain = simulate_open_loop(plant, replace(run, refresh=None))
    assert plain.n_relinearisations > 100  # the hinge swing crosses the thresholds
    # the gate refreshes as the attitude turns (0.2 rad: ~11 times in 100 s), not per swing
    assert 5 * gated.n_relinearisations < plain.n_relinearisations
    assert gated.n_refresh_skipped > 100
    dyn = plant_dynamics(plant)
    w = np.zeros(plant.layout.nw)
    ref = solve_ivp(
        lambda _t, x: np.asarray(dyn.f(x, w)).ravel(),
        (0.0, run.duration),
        run.x0,
        method="DOP853",
        t_eval=gated.t,
        rtol=1e-12,
        atol=1e-14,
    )
    L = plant.layout
    X_ref = ref.y.T
    X_ref[:, L.quat] /= np.linalg.norm(X_ref[:, L.quat], axis=1, keepdims=True)
    for res, tol in ((gated, 2e-11), (plain, 2e-11)):
        d_phi = np.max(np.abs(res.x[:, L.s.start] - X_ref[:, L.s.start]))
        d_att = np.max(attitude_error(res.x[:, L.quat], X_ref[:, L.quat]))
        # Tolerance 2e-11 rad over 100 s: Basilisk's RK4 at 10 ms errs 1.5e-10 rad (hinge)
        # and 2.5e-11 rad (attitude) on this case (bench_basilisk.py), the accuracy to
        # match; measured here 1.2e-12 and 1.0e-12 with the gate (20 refreshes), 1.4e-12 and
        # 3.4e-13 with the 261 of the thresholds alone; DOP853's own error ~1e-13. A gate that
        # skipped refreshes the accuracy needs would exceed it (one linearisation for the
        # run at 2 ms: 1.5e-10 rad attitude error over 1000 s).
        assert d_phi < tol and d_att < tol, (d_phi, d_att)


def _gate(active: bool) -> RefreshGate:
    def jac(x, w):  # noqa: ANN001, ANN202 - a linear part that changes with x[0]
        return np.diag([x[0], 0.0, 0.0]) * (1.0 if active else 1e6)

    gate = RefreshGate(
        jac,
        h=0.01,
        angle_idx=np.array([0]),
        rate_idx=np.array([1]),
        policy=RelinPolicy(d_angle=0.1, d_rate=0.1),
        gate=NonStiffRefresh(drift_limit=0.01, max_factor=10.0),
    )
    gate.linearised(np.array([1.0, 0.0, 0.0]), np.zeros(1))
    return gate


def test_gate_decisions() -> None:
    x_lin = np.array([1.0, 0.0, 0.0])
    rows = np.array([[1.05, 0.0, 0.0], [1.5, 0.0, 0.0], [2.5, 0.0, 0.0], [1.0, 0.3, 0.0]])
    # thresholds alone (stiff: h ||J||_1 = 1e4 > 0.1): the first crossing, row 1
    stiff = _gate(active=False)
    assert not stiff.active and stiff.first_needed(rows, x_lin) == 1
    # non-stiff: sensitivity h |dJ/dx0|_1 = 0.01, so row 1 (moved 0.5: 0.005) is kept and
    # row 2 (moved 1.5 > max_factor * 0.1) refreshes; the rate's sensitivity is 0
    gate = _gate(active=True)
    assert gate.active and gate.first_needed(rows, x_lin) == 2
    assert gate.n_skipped == 1
    assert gate.first_needed(rows[[0, 3]], x_lin) is None  # rate 0.3: no change in J
    assert gate.needed(np.array([1.0, 1.5, 0.0]), x_lin)  # beyond 10 x the rate threshold


def test_blas_threads_limited_for_small_matrices_only() -> None:
    threadpoolctl = pytest.importorskip("threadpoolctl")

    def counts() -> list[int]:
        return [
            i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"
        ]

    before = counts()
    with small_matrix_threads(15):
        assert all(n == 1 for n in counts())
    assert counts() == before
    with small_matrix_threads(SMALL_ORDER + 1):
        assert counts() == before
