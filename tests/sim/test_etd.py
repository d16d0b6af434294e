"""The ETDRK4 integrator: phi-functions, order, and agreement with an independent solver."""

from __future__ import annotations

import numpy as np
import scipy.integrate as si

from acs.model.nonlinear import NonlinearPlant
from acs.sim.etd import ETDRK4, phi_functions, phi_functions_fast
from acs.sim.plant_dynamics import plant_dynamics
from tests.model.conftest_models import seed_sat


def test_phi_functions_fast_match_augmented_expm():
    """Balancing, Taylor series and doubling against the augmented-matrix exponential, for a
    non-normal matrix with the spread of a flexible plant (eigenvalues from ~0 to i*1e3,
    ||Z||_1 = 5e3, ~14 doublings), at ``Z`` and ``Z/2`` (the ETDRK4 half step). Tolerance
    1e-9: both algorithms carry round-off growing like eps ||Z|| 2^s."""
    rng = np.random.default_rng(0)
    n = 12
    w = np.logspace(-1, 3, n // 2)
    A = np.zeros((n, n))
    for k, wk in enumerate(w):
        A[2 * k : 2 * k + 2, 2 * k : 2 * k + 2] = [[0, 1], [-(wk**2), -0.01 * wk]]
    T = np.eye(n) + 0.1 * rng.normal(size=(n, n))
    A = T @ A @ np.linalg.inv(T)
    Z = 2.5e-3 * A
    for Zk in (Z, Z / 2):
        for got, want in zip(phi_functions_fast(Zk), phi_functions(Zk), strict=True):
            assert np.max(np.abs(got - want)) <= 1e-9 * np.max(np.abs(want))


def _seed_run(h: float, T: float):
    plant = NonlinearPlant(seed_sat(), gravity_gradient=False)
    L = plant.layout
    dyn = plant_dynamics(plant)
    x0 = plant.initial_state(omega=np.deg2rad([1.0, -2.0, 1.5]), phi_dot={"panel": 0.05})
    x0[L.s.start + 1] = 0.02
    w = np.zeros(L.nw)
    w[0:3] = [0.2, -0.1, 0.05]
    w[3] = 0.3
    integ = ETDRK4(
        dyn.f,
        dyn.jac,
        h=h,
        angle_idx=np.array([L.s.start]),
        rate_idx=np.arange(L.u.start, L.u.start + 4),
        quat_idx=L.quat,
        f_graph=dyn.f_graph,
    )
    n = int(round(T / h))
    x = x0
    for _ in range(n // 100):
        x = integ.advance(x, w, 100)[:, -1]
    return plant, dyn, x0, w, x


def test_etd_agrees_with_dop853():
    """Seed satellite, all 27 modes, bus and hinge torques, 2 s: ETDRK4 (h = 1 ms) against
    scipy's DOP853 at rtol 1e-11 on the same equations. Agreement to 1e-7 of each state
    group's scale (both methods' errors are far below; the bound allows for the
    quaternion renormalisation of ETD)."""
    plant, dyn, x0, w, x_etd = _seed_run(1e-3, 2.0)
    sol = si.solve_ivp(
        lambda t, x: np.array(dyn.f(x, w)).ravel(),
        (0.0, 2.0),
        x0,
        method="DOP853",
        rtol=1e-11,
        atol=1e-13,
    )
    x_ref = sol.y[:, -1]
    L = plant.layout
    for sl in (L.quat, L.s, L.u):
        scale = np.max(np.abs(x_ref[sl])) + 1e-300
        assert np.max(np.abs(x_etd[sl] - x_ref[sl])) <= 1e-7 * scale


def test_etd_is_fourth_order():
    """Halving the step divides the error (against a 4x finer run) by ~16 (> 10 allowed:
    the asymptotic regime is not exact at these steps)."""
    _, _, _, _, x_ref = _seed_run(0.5e-3, 1.0)
    errs = []
    for h in (4e-3, 2e-3):
        x = _seed_run(h, 1.0)[-1]
        errs.append(np.max(np.abs(x - x_ref)))
    assert errs[0] / errs[1] > 10
