"""Linear closed-loop steps and wrapped external time histories."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from acs.analysis import StepComparison, step_response, time_response
from acs.errors import AcsInputError
from tests.analysis.loops import KD, KP, J, rigid_pd, siso


def test_rigid_pd_step_matches_the_second_order_solution():
    r = step_response(rigid_pd(), reference="theta_x", duration=60.0, n_points=601)
    # J th'' + kd th' + kp th = kp r: wn^2 = kp/J, 2 zeta wn = kd/J
    wn = np.sqrt(KP / J)
    zeta = KD / J / (2 * wn)
    wd = wn * np.sqrt(1 - zeta**2) if zeta < 1 else None
    t = r.t
    if wd is None:  # overdamped: two real poles
        p1, p2 = np.roots([J, KD, KP])
        want = 1 + (p2 * np.exp(p1 * t) - p1 * np.exp(p2 * t)) / (p1 - p2)
    else:
        want = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
    np.testing.assert_allclose(r.signal("theta_x"), want, atol=1e-9)
    assert r.names == ("theta_x", "omega_x") and r.label == "linear"


def test_sampled_step_uses_the_period():
    r = step_response(siso(ct.tf([0.5], [1.0, -1.0], 0.1)), reference="y", duration=1.0)
    np.testing.assert_allclose(np.diff(r.t), 0.1)
    # y[k+1] = y[k] + 0.5 (1 - y[k]) -> 1 - 0.5^k
    np.testing.assert_allclose(r.signal("y"), 1 - 0.5 ** np.arange(r.t.size), atol=1e-12)


def test_comparison_and_validation():
    lin = step_response(rigid_pd(), reference="theta_x", duration=10.0)
    ext = time_response(lin.t, lin.y * 1.01, names=lin.names, label="nonlinear")
    cmp = StepComparison(title="0.1 deg step", responses=(lin, ext))
    assert cmp.to_dict()["responses"][1] == {"label": "nonlinear", "names": list(lin.names)}
    with pytest.raises(AcsInputError, match="at least one"):
        StepComparison(title="x", responses=())
    with pytest.raises(AcsInputError, match="increasing"):
        time_response([0.0, 0.0, 1.0], [1, 2, 3], names=("a",), label="bad")
    with pytest.raises(AcsInputError, match="shape"):
        time_response([0.0, 1.0], [[1, 2]], names=("a",), label="bad")
    with pytest.raises(AcsInputError, match="non-finite"):
        time_response([0.0, 1.0], [1.0, np.nan], names=("a",), label="bad")
    with pytest.raises(AcsInputError, match="no sensor"):
        step_response(rigid_pd(), reference="theta_q", duration=1.0)
    with pytest.raises(KeyError, match="no signal"):
        lin.signal("omega_z")
