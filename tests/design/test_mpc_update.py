"""The incremental MPC update (acs.design.mpc_update) against the full update of every vector.

Oracle: the same controller with ``QpUpdate.changes`` replaced by the full
``qp.vectors(...)`` (q, l and u recomputed and sent every step, the behaviour before the
incremental update), flown on the same closed loop.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from acs.design.mpc import MpcController, MpcSettings, design_mpc
from acs.design.mpc_qp import QpFormulation, StateBounds
from acs.design.mpc_update import QpUpdate
from tests.design.test_mpc import (
    W,
    setup,  # noqa: F401  (the module fixture, shared)
)

DEG = math.pi / 180

BOUNDS = {
    "torque only": StateBounds(),
    "soft rate + momentum": StateBounds(rate_max=(0.2 * DEG,) * 3, momentum_max=(0.05,) * 3),
}


def _full(ctrl: MpcController):  # noqa: ANN202
    def changes(xi0, alpha, u_ff, omega_ref, h0):  # noqa: ANN001, ANN202
        v = ctrl.qp.vectors(xi0, alpha, u_ff, omega_ref, h0)
        return {"q": v.q, "l": v.l, "u": v.u}

    return changes


def _loop(ctrl: MpcController, sp, est, p, steps: int) -> tuple[np.ndarray, list[set[str]]]:  # noqa: ANN001
    """Closed loop from a 3 deg error; alpha_ref steps at 1/3 of the run, omega_ref at 2/3
    (so the box, rate and momentum inputs all change at least once)."""
    names = list(p.state_names)
    iy = [names.index(s) for s in est.measurement_names]
    x = np.zeros(sp.Phi.shape[0])
    x[0:3] = 3 * DEG
    up = np.zeros(3)
    us, sent = [], []
    inner = ctrl._update.changes

    def spy(*a):  # noqa: ANN002, ANN202
        out = inner(*a)
        sent.append(set(out))
        return out

    ctrl._update.changes = spy
    for k in range(steps):
        alpha = np.full(3, 2e-6) if k >= steps // 3 else np.zeros(3)
        omega_ref = np.full(3, 1e-4) if k >= 2 * steps // 3 else np.zeros(3)
        u = ctrl.command(x[iy], alpha, omega_ref)
        us.append(u)
        x = sp.Phi @ x + sp.G0 @ u + sp.G1 @ up + sp.Ga @ alpha
        up = u
    return np.array(us), sent


@pytest.mark.parametrize("form", list(QpFormulation))
@pytest.mark.parametrize("bounds", list(BOUNDS))
def test_incremental_update_equals_full_update(setup, form, bounds: str) -> None:  # noqa: ANN001, F811
    p, sp, est = setup
    s = MpcSettings(horizon=8, formulation=form, bounds=BOUNDS[bounds])
    d = design_mpc(p, sp, est, W, s)
    fast, ref = MpcController(d), MpcController(d)
    ref._update.changes = _full(ref)
    steps = 45
    u_fast, sent = _loop(fast, sp, est, p, steps)
    u_ref, _ = _loop(ref, sp, est, p, steps)
    assert np.any(np.isclose(np.abs(u_ref), 0.2))  # the torque bounds are active somewhere
    # Same QP, same warm start, same OSQP iterations: equal to rounding. 1e-12 N m (1e-11 of
    # the 0.2 N m bound) allows only for a different order of the q summation.
    np.testing.assert_allclose(u_fast, u_ref, rtol=0, atol=1e-12)
    assert [i.iterations for i in fast.log] == [i.iterations for i in ref.log]
    n_bounds = sum("l" in c for c in sent)
    if form is QpFormulation.CONDENSED and bounds == "torque only":
        # l, u move only with u_ff = clip(J alpha): sent at the start and when alpha steps
        assert n_bounds == 2
        assert all("q" in c for c in sent)
    elif form is QpFormulation.SPARSE:
        assert n_bounds == steps  # the dynamics rows move with xi0 every step
        assert sum("q" in c for c in sent) == 1  # q is constant: sent once


def test_invalidate_resends_everything(setup) -> None:  # noqa: ANN001, F811
    p, sp, est = setup
    d = design_mpc(p, sp, est, W, MpcSettings(horizon=5))
    up = QpUpdate(MpcController(d).qp)
    args = (np.zeros(up.qp.model.na), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
    assert set(up.changes(*args)) == {"q", "l", "u"}
    assert set(up.changes(*args)) == {"q"}
    up.invalidate()
    assert set(up.changes(*args)) == {"q", "l", "u"}


def test_update_error_invalidates(setup, monkeypatch) -> None:  # noqa: ANN001, F811
    """After an update that raised, the next step sends every vector again."""
    p, sp, est = setup
    ctrl = MpcController(design_mpc(p, sp, est, W, MpcSettings(horizon=5)))
    y = np.zeros(len(est.measurement_names))
    ctrl.command(y, np.zeros(3), np.zeros(3))
    calls: list[set[str]] = []
    real = ctrl._solver.update

    def flaky(**kw):  # noqa: ANN003, ANN202
        calls.append(set(kw))
        if len(calls) == 1:
            raise RuntimeError("update failed")
        return real(**kw)

    monkeypatch.setattr(ctrl._solver, "update", flaky)
    ctrl.command(y, np.zeros(3), np.zeros(3))
    assert ctrl.log[-1].fallback is not None
    ctrl.command(y, np.zeros(3), np.zeros(3))
    assert calls[1] == {"q", "l", "u"}
