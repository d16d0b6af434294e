"""The exported structured forms re-implemented from the export alone reproduce the law flown.

A flight-software team implements the LQG from :class:`EstimatorData` (the equations of
:mod:`acs.export.discrete`, in their order) and the MPC QP from :class:`MpcData`; these
tests are such implementations, checked against the Python controllers.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import osqp
import pytest

from acs.design.mpc import MpcController
from acs.export.discrete import signal_unit
from acs.io.export_file import json_text, read_json
from tests.export.conftest import BUNDLED, bundled, excitation, python_commands


def _lqg_from_export(ex, Y: np.ndarray) -> np.ndarray:  # noqa: ANN001
    e = ex.estimator
    names = [s.name for s in ex.inputs]
    iy = [names.index(n) for n in e.measurement_names]
    ia = [names.index(f"alpha_ref_{a}") for a in "xyz"] if "alpha_ref_x" in names else None
    x = np.zeros(e.Phi.shape[0])
    up = np.zeros(e.Ku.shape[1])
    xi = np.zeros(e.KI.shape[1])
    out = []
    for row in Y:
        y = row[iy]
        a = row[ia] if ia is not None else np.zeros(3)
        xp = x + e.M @ (y - e.C @ x)  # measurement update
        u = -e.Kx @ (e.S @ xp) - e.Ku @ up - e.KI @ xi + (e.J_ff - e.K_alpha) @ a
        x = e.Phi @ xp + e.G0 @ u + e.Ga @ a + (e.G1 @ up if up.size else 0.0)
        if xi.size:
            xi = xi + ex.dt * e.C_theta @ (e.S @ xp)
        if up.size:
            up = u
        out.append(u)
    return np.array(out)


def test_lqg_estimator_in_application_order_reproduces_the_flown_compensator() -> None:
    _, _, cd, ex = bundled("seed_lqg")
    ctrl = cd.new_controller()
    Y = excitation(2000, len(ctrl.input_names), seed=3)
    U = python_commands(ctrl, Y)
    Ue = _lqg_from_export(ex, Y)
    assert ex.estimator.Ku.shape == (3, 3)  # the 20 ms delay: T_*_prev states
    # 1e-10 of the peak: two algebraically equal forms (the flown matrices are products of
    # these, e.g. A = Phi (I - M C) + G0 Cu), rounding differs by the product conditioning
    np.testing.assert_allclose(Ue, U, rtol=0, atol=1e-10 * np.abs(U).max())


def _mpc_vectors(t, xi0, alpha, omega_ref, h0):  # noqa: ANN001, ANN202
    """``q, l, u, u_ff`` from the exported tree alone (as read back from the JSON file)."""
    m = t["mpc"]
    N, T, dt = m["horizon"], m["torque_max"], t["sample_time_s"]
    u_ff = np.clip(t["estimator"]["J_ff"] @ alpha, -T, T)
    q = np.concatenate([m["Fx"] @ xi0 + m["Fa"] @ alpha, m["q_slack"]])
    lo, hi = [], []
    for name, rows in zip(m["block_names"], m["block_rows"], strict=True):
        if name == "box":
            lb, ub = np.tile(-T - u_ff, N), np.tile(T - u_ff, N)
        elif name.startswith("rate"):
            o = m["Rx"] @ xi0 + m["Ra"] @ alpha + np.tile(omega_ref, N)
            w = np.tile(m["rate_max"], N)
            lb, ub = -w - o, w - o
        elif name.startswith("momentum"):
            k = np.repeat(np.arange(1, N + 1), 3)
            o = np.tile(h0, N) - dt * k * np.tile(u_ff, N)
            hm = np.tile(m["momentum_max"], N)
            lb, ub = -hm - o, hm - o
        else:  # slacks >= 0
            lb, ub = np.zeros(rows), np.full(rows, np.inf)
        if name.endswith("_upper"):
            lb = np.full(rows, -np.inf)
        if name.endswith("_lower"):
            ub = np.full(rows, np.inf)
        assert lb.size == rows
        lo.append(lb)
        hi.append(ub)
    return q, np.concatenate(lo), np.concatenate(hi), u_ff


@pytest.mark.parametrize("push", [0.0, 1.0, 30.0])
def test_mpc_qp_from_export_gives_the_controllers_command(push: float) -> None:
    _, _, cd, ex = bundled("seed_mpc")
    m = ex.mpc
    # no wall-clock limit here (the 2 test cores are shared); the iteration cap stays
    d = replace(cd.details, settings=replace(cd.details.settings, time_limit=0.0))
    ctrl = MpcController(d, name="ref")
    names = list(ex.estimator.state_names)
    xi0 = np.zeros(m.Fx.shape[1])
    # an attitude and rate error: push = 30 saturates the torque box (|u| > 0.29 N m)
    for i, a in enumerate("xyz"):
        xi0[names.index(f"theta_{a}")] = push * 1e-3 * (1.0 + 0.5 * i)
        xi0[names.index(f"omega_{a}")] = -push * 1e-5 * (2.0 - i)
    alpha = np.array([1e-5, -2e-5, 3e-5])
    u_ref, info = ctrl.solve_at(xi0, alpha=alpha)
    assert info.fallback is None
    t = read_json(json_text(ex.as_tree()))
    q, lo, hi, u_ff = _mpc_vectors(t, xi0, alpha, np.zeros(3), np.zeros(3))
    from scipy import sparse

    s = osqp.OSQP()
    P = sparse.csc_matrix(np.triu(t["mpc"]["P"]))
    s.setup(P, q, sparse.csc_matrix(t["mpc"]["A"]), lo, hi, eps_abs=1e-10, eps_rel=1e-10,
            max_iter=200000, polishing=False, verbose=False)  # fmt: skip
    z = s.solve(raise_error=True).x
    u = np.clip(u_ff + z[:3], -m.torque_max, m.torque_max)
    # the controller solves to its design tolerance (eps_abs = eps_rel = 1e-6 on the
    # normalised QP), the reference to 1e-10: the commands agree to the controller's QP
    # tolerance, 1e-5 of the torque bound (measured: 6.5e-7 N m with the box active)
    np.testing.assert_allclose(u, u_ref, rtol=0, atol=1e-5 * m.torque_max.max())
    # unconstrained: the exported explicit gain is the LQR law (principle of optimality)
    np.testing.assert_allclose(m.K, cd.details.K_lqr, rtol=0, atol=1e-8 * np.abs(m.K).max())


@pytest.mark.parametrize("name", BUNDLED)
def test_signal_names_and_units(name: str) -> None:
    _, _, _, ex = bundled(name)
    assert [s.name for s in ex.outputs] == ["T_x", "T_y", "T_z"]
    assert all(s.unit == "N m" and s.scale == 1.0 for s in ex.outputs)
    units = {s.name: s.unit for s in ex.inputs}
    assert units["theta_x"] == "rad" and units["omega_z"] == "rad/s"
    assert signal_unit("alpha_ref_y") == "rad/s^2" and signal_unit("wheel3_h") == "N m s"
    assert ex.delay_s == pytest.approx(ex.delay_samples * ex.dt, rel=1e-15)
