"""Modal frequency-response evaluator against python-control's direct evaluation."""

from __future__ import annotations

import functools

import control as ct
import numpy as np
import pytest
import scipy.signal

from acs.analysis.freqresp import ATTITUDES, TORQUES, ModalResponse, select_channels
from acs.errors import AcsInputError
from acs.model.truncated_model import linear_model
from tests.model.conftest_models import seed_sat


def reference(sys: ct.StateSpace, omega: np.ndarray) -> np.ndarray:
    return (
        np.asarray(ct.frequency_response(sys, omega).complex)
        .reshape(sys.noutputs, sys.ninputs, -1)
        .transpose(2, 0, 1)
    )


def normwise(G: np.ndarray, R: np.ndarray) -> float:
    return float(np.max(np.max(np.abs(G - R), axis=(1, 2)) / np.max(np.abs(R), axis=(1, 2))))


@functools.cache
def seed_linear():
    return linear_model(seed_sat())[0]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_stable_mimo_matches_control(seed):
    sys = ct.rss(12, 3, 2, strictly_proper=False)
    rng = np.random.default_rng(seed)
    sys = ct.ss(sys.A, rng.normal(size=(12, 2)), rng.normal(size=(3, 12)), rng.normal(size=(3, 2)))
    w = np.logspace(-2, 2, 300)
    G = ModalResponse.from_statespace(sys).frequency_response(w)
    # Random systems can be ill-conditioned; 1e-9 normwise is far below any plotting need.
    assert normwise(G, reference(sys, w)) < 1e-9


def test_defective_rigid_body_block_goes_dense():
    """Double integrators (Jordan blocks at 0) plus two modes: exact, with a dense block."""
    s = ct.tf("s")
    g = 1 / s**2 + 0.3 / (s**2 + 0.02 * s + 4.0) + 0.1 / (s**2 + 0.1 * s + 100.0)
    # scipy's companion form: the double pole at 0 exact (control.ss would use slycot if
    # installed, whose realisation splits it; tests/analysis/test_realisation.py covers that)
    num, den = np.asarray(g.num[0][0]), np.asarray(g.den[0][0])
    one = ct.ss(*scipy.signal.tf2ss(num, den))
    sys = ct.append(one, ct.ss(*scipy.signal.tf2ss(2 * num, den)))
    ev = ModalResponse.from_statespace(sys)
    assert ev.dense_poles.size == 4  # the two double poles at 0
    w = np.logspace(-2, 3, 400)
    assert normwise(ev.frequency_response(w), reference(sys, w)) < 1e-11
    assert np.all(~np.isfinite(ev.frequency_response([0.0])[0].diagonal()))  # pole at s = 0


def test_discrete_matches_control():
    sys = ct.sample_system(ct.ss(ct.tf([1.0, 2.0], [1.0, 0.4, 25.0]) * ct.tf(1, [1, 0])), 0.05)
    w = np.linspace(0.01, np.pi / 0.05, 500)
    G = ModalResponse.from_statespace(sys).frequency_response(w)
    assert normwise(G, reference(sys, w)) < 1e-11


def test_static_system():
    sys = ct.ss([], [], [], [[2.0, -1.0]])
    G = ModalResponse.from_statespace(sys).frequency_response([0.0, 1.0, 10.0])
    np.testing.assert_array_equal(G, np.broadcast_to([[2.0, -1.0]], (3, 1, 2)))


def test_seed_satellite_torque_to_attitude_1e9():
    lin = seed_linear()
    sub = select_channels(lin.sys, TORQUES, ATTITUDES)
    w = np.logspace(-2, 4, 1000)
    ev = ModalResponse.from_linear_model(lin)
    assert ev.input_labels == TORQUES and ev.output_labels == ATTITUDES
    assert normwise(ev.frequency_response(w), reference(sub, w)) < 1e-9


def test_modes_named_uniquely_with_frequencies_of_the_poles():
    lin = seed_linear()
    ev = ModalResponse.from_linear_model(lin)
    modes = ev.modes()
    names = [m.name for m in modes]
    assert len(set(names)) == len(names)
    assert names[:4] == ["panel_phi", "antenna_q1", "antenna_q2", "panel_q1"]
    eig = np.linalg.eigvals(np.asarray(lin.sys.A))
    for m in modes:
        assert np.min(np.abs(np.abs(eig) - m.omega)) < 1e-8 * m.omega
    assert all(a.omega <= b.omega for a, b in zip(modes, modes[1:], strict=False))


def test_moving_a_mode_keeps_its_mode_shape():
    """phi^2 / (s^2 + 2 z w s + w^2) moved to (w', z') is exactly the new second-order term."""
    w0, z0, phi2 = 5.0, 0.01, 0.3
    s = ct.tf("s")
    sys = ct.ss(1 / s**2 + phi2 / (s**2 + 2 * z0 * w0 * s + w0**2))
    ev = ModalResponse.from_statespace(sys)
    (mode,) = ev.modes()
    assert mode.omega == pytest.approx(w0, rel=1e-12) and mode.zeta == pytest.approx(z0)
    w1, z1 = 6.0, 0.002
    moved = ev.with_pole(mode.index, ev.pole_from_mode(w1, z1))
    want = ct.ss(1 / s**2 + phi2 / (s**2 + 2 * z1 * w1 * s + w1**2))
    w = np.logspace(-1, 2, 300)
    assert normwise(moved.frequency_response(w), reference(want, w)) < 1e-11
    x = 1j * w
    delta = ev.pair_response(mode.index, x, pole=ev.pole_from_mode(w1, z1)) - ev.pair_response(
        mode.index, x
    )
    np.testing.assert_allclose(ev(x) + delta, moved(x), rtol=1e-12)


def test_select_channels_rejects_unknown_names():
    sys = seed_linear().sys
    with pytest.raises(AcsInputError, match="no input 'T_q'"):
        select_channels(sys, ("T_q",), None)
    with pytest.raises(AcsInputError, match="no output 'theta_w'"):
        ModalResponse.from_statespace(sys, outputs=("theta_w",))


def test_discrete_pole_at_the_origin_is_no_mode(recwarn):
    """A one-sample delay state (pole at z = 0), as in a sampled design plant."""
    dt = 0.1
    delay = ct.tf([1.0], [1.0, 0.0], dt)  # 1 / z
    g = ct.ss(delay * ct.sample_system(ct.tf(1.0, [1.0, 0.02, 4.0]), dt))
    ev = ModalResponse.from_statespace(g)
    (mode,) = ev.modes()
    assert mode.omega == pytest.approx(2.0, rel=1e-3)
    w = np.linspace(0.1, np.pi / dt, 200)
    assert normwise(ev.frequency_response(w), reference(g, w)) < 1e-11
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]
