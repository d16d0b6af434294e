"""Disk margins against Seiler, Packard & Gahinet (2020), python-control and brute force.

Published values used here:

* SISO ``L = 25 / (s^3 + 10 s^2 + 10 s + 10)`` (the paper's first example): balanced disk
  margin 0.46, disk-based gain margin +-4.05 dB, phase margin +-25.8 deg, near 1.94 rad/s
  (also python-control's own test values).
* MIMO spinning satellite (the paper's and MathWorks' example), ``a = 10``, ``K = I``:
  every loop-at-a-time loop is ``1/s`` (disk margin 2: infinite gain margin, 90 deg), yet the
  multiloop disk margin is only about 0.1 (quoted as 0.0997): simultaneous gains of about
  [0.905, 1.105] (+-0.87 dB) and +-5.7 deg destabilise. (The full text of the paper was not
  at hand; the test pins the value to brute-force ``mu`` and checks the quoted figures to
  their stated precision.)
* Same plant, ``K = [[1, -2], [0, 1]]`` (MathWorks' ``diskmargin`` example, python-control's
  test): multiloop disk margin 0.3754, +-3.3 dB, +-21.26 deg at DC. That value is an upper
  bound on ``mu`` rounded; the exact two-block ``mu`` (brute force below) gives 0.37615.
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
from scipy.optimize import brentq

from acs.analysis import AnalysisSettings, FeedbackLoop, LoopPoint, analyse_loop
from acs.analysis.disk import (
    disk_gain_phase,
    mu_upper_bound,
    multiloop_disk_margin,
    siso_disk_margin,
)
from acs.analysis.freqresp import ModalResponse
from acs.errors import AcsInputError
from tests.analysis.loops import siso

A_SPIN = 10.0


def spinning_satellite(K: np.ndarray) -> FeedbackLoop:
    a = A_SPIN
    P = ct.ss(
        [[0, a], [-a, 0]],
        np.eye(2),
        [[1, a], [-a, 1]],
        0,
        inputs=["u1", "u2"],
        outputs=["v1", "v2"],
        name="spin",
    )
    C = ct.ss([], [], [], K, inputs=["v1", "v2"], outputs=["u1", "u2"], name="K")
    return FeedbackLoop(P, C, name="spinning_satellite")


def mu_two_blocks(M: np.ndarray, n_phase: int = 20000) -> float:
    """Exact mu of a 2x2 matrix for two complex scalars, by brute force: the smallest ``r``
    with ``det(I - M diag(d1, d2)) = 0``, ``|d1| = r >= |d2|``, ``d2 = (1 - m11 d1)/(m22 -
    det(M) d1)``."""
    dm = np.linalg.det(M)
    th = np.linspace(0.0, 2 * np.pi, n_phase, endpoint=False)

    def g(r):
        d1 = r * np.exp(1j * th)
        return np.min(np.abs((1 - M[0, 0] * d1) / (M[1, 1] - dm * d1))) - r

    rs = np.geomspace(1e-3, 1e3, 200)
    gs = np.array([g(r) for r in rs])
    i = int(np.flatnonzero(gs <= 0)[0])
    return 1.0 / brentq(g, rs[i - 1], rs[i], xtol=1e-15)


def test_siso_published_example_and_control_on_the_same_grid():
    L = ct.tf(25, [1, 10, 10, 10])
    ev = ModalResponse.from_statespace(ct.ss(L))
    w = np.logspace(-1, 2, 1001)

    def f(x):
        return ev.frequency_response(x)[:, 0, 0]

    dm = siso_disk_margin(f, w)
    assert dm.alpha == pytest.approx(0.46, abs=0.005)
    assert dm.gain_margin_db[1] == pytest.approx(4.05, abs=0.005)
    assert dm.gain_margin_db[0] == pytest.approx(-4.05, abs=0.005)
    assert dm.phase_margin_deg == pytest.approx(25.8, abs=0.05)
    assert dm.omega == pytest.approx(1.94, abs=0.02)
    for skew in (-1.0, 0.0, 1.0, 0.5):
        DM, DGM, DPM = ct.disk_margins(L, w, skew=skew, returnall=True)
        ours = siso_disk_margin(f, w, skew=skew)
        np.testing.assert_allclose(ours.alpha_curve, DM, rtol=1e-12)
        # The refined minimum is at or below the grid minimum python-control reports.
        assert ours.alpha <= DM.min() * (1 + 1e-12)
        assert ours.alpha == pytest.approx(DM.min(), rel=1e-3)  # grid spacing 0.7 %
        i = int(np.argmin(DM))
        g = disk_gain_phase(DM[i], skew)
        assert 20 * np.log10(min(1 / g[0], g[1])) == pytest.approx(DGM[i], rel=1e-12)
        assert g[2] == pytest.approx(DPM[i], rel=1e-12)


def test_sensitivity_disk_is_the_modulus_margin():
    L = ct.tf(25, [1, 10, 10, 10])
    a = analyse_loop(siso(L), settings=AnalysisSettings(flexible=None, skew=1.0))
    ch = a.input.channels[0]
    assert ch.disk.alpha == pytest.approx(ch.classical.modulus_margin, rel=1e-9)
    assert ch.disk.alpha == pytest.approx(ct.stability_margins(L)[2], rel=1e-9)


def test_spinning_satellite_loop_at_a_time_versus_multiloop():
    loop = spinning_satellite(np.eye(2))
    a = analyse_loop(loop, settings=AnalysisSettings(flexible=None))
    assert a.stability.stable
    for pa in (a.input, a.output):
        for ch in pa.channels:  # each loop alone is 1/s: infinite GM, 90 deg, disk 2
            assert ch.classical.gain_margin_db == np.inf
            assert ch.classical.phase_margin_deg == pytest.approx(90.0, abs=1e-9)
            # |S - 1/2| = 1/2 at every frequency; 1e-5: the undamped plant poles at +-10j
            # cancel in l = L11 - L12 L21 / (1 + L22) only to that precision next to them.
            assert ch.disk.alpha == pytest.approx(2.0, rel=1e-5)
        m = pa.multiloop_disk
        assert m.method == "exact" and m.multiloop
        assert m.alpha == pytest.approx(0.0997, abs=1e-4)
        assert m.gain_margin[0] == pytest.approx(0.905, abs=5e-4)
        assert m.gain_margin[1] == pytest.approx(1.105, abs=5e-4)
        assert m.phase_margin_deg == pytest.approx(5.7, abs=0.05)
    # Exact: brute-force two-block mu at the worst frequency, and larger margins elsewhere.
    ev = loop.P

    def M(w):
        L = ev.frequency_response([w])[0]
        return np.linalg.inv(np.eye(2) + L) - 0.5 * np.eye(2)

    m = a.input.multiloop_disk
    assert m.alpha == pytest.approx(1.0 / mu_two_blocks(M(m.omega)), rel=1e-7)
    for w in (0.0, 0.5 * m.omega, 2.0 * m.omega, 1.0):
        assert 1.0 / mu_two_blocks(M(w), n_phase=4000) > m.alpha


def test_spinning_satellite_with_coupled_controller_published_and_exact():
    K = np.array([[1.0, -2.0], [0.0, 1.0]])
    a = analyse_loop(spinning_satellite(K), settings=AnalysisSettings(flexible=None))
    P0 = np.array([[1, A_SPIN], [-A_SPIN, 1]]) @ np.linalg.inv(
        -np.array([[0, A_SPIN], [-A_SPIN, 0]])
    )
    for pa, L0 in ((a.input, K @ P0), (a.output, P0 @ K)):
        m = pa.multiloop_disk
        assert m.omega < 1e-6  # worst at DC
        assert m.alpha == pytest.approx(0.3754, abs=1e-3)  # published (rounded bound)
        exact = 1.0 / mu_two_blocks(np.linalg.inv(np.eye(2) + L0) - 0.5 * np.eye(2))
        assert m.alpha == pytest.approx(exact, rel=1e-7)
        assert m.gain_margin_db[1] == pytest.approx(3.3, abs=0.02)
        assert m.phase_margin_deg == pytest.approx(21.26, abs=0.05)


def test_mu_upper_bound_special_cases():
    rng = np.random.default_rng(3)
    D = np.diag([0.3, 2.0 + 1j, -0.5])
    assert mu_upper_bound(D)[0] == pytest.approx(abs(2.0 + 1j), rel=1e-9)
    a = rng.normal(size=3) + 1j * rng.normal(size=3)
    b = rng.normal(size=3) + 1j * rng.normal(size=3)
    # Rank one: mu = sum |a_i b_i| (the bound is exact for any number of blocks here).
    assert mu_upper_bound(np.outer(a, b))[0] == pytest.approx(np.sum(np.abs(a * b)), rel=1e-7)
    M = rng.normal(size=(3, 3)) + 1j * rng.normal(size=(3, 3))
    mu, _ = mu_upper_bound(M)
    rho = np.max(np.abs(np.linalg.eigvals(M)))
    assert rho * (1 - 1e-9) <= mu <= np.linalg.norm(M, 2) * (1 + 1e-12)


def test_multiloop_of_one_loop_is_the_siso_margin():
    L = ct.tf(25, [1, 10, 10, 10])
    ev = ModalResponse.from_statespace(ct.ss(L))
    w = np.logspace(-1, 2, 500)
    m = multiloop_disk_margin(ev.frequency_response, w)
    s = siso_disk_margin(lambda x: ev.frequency_response(x)[:, 0, 0], w)
    assert m.alpha == pytest.approx(s.alpha, rel=1e-9)


def test_disk_gain_phase_formulas():
    gmin, gmax, ph = disk_gain_phase(0.46, 0.0)
    assert gmin * gmax == pytest.approx(1.0)  # balanced disk: symmetric in dB
    assert disk_gain_phase(2.0, 0.0)[1] == np.inf and disk_gain_phase(2.0, 0.0)[2] == 90.0
    assert disk_gain_phase(np.inf, 0.0) == (0.0, np.inf, 180.0)
    with pytest.raises(AcsInputError, match="skew"):
        siso_disk_margin(lambda w: w + 0j, np.array([1.0, 2.0]), skew=np.nan)


def test_unstable_loop_reports_no_disk_margins():
    a = analyse_loop(spinning_satellite(-np.eye(2)))
    assert not a.stability.stable and a.input is None and a.output is None
    with pytest.raises(ValueError, match="unstable"):
        a.at(LoopPoint.INPUT)


def test_mu_bound_with_a_decoupled_channel() -> None:
    """The two-wing satellite at a hinge angle of 180 deg decouples the y loop (couplings
    ~1e-17): the old Osborne start then drove its scaling to 0 and the SVD to NaN. The bound
    must be finite and lie between the spectral radius and sigma_max (mu's bounds)."""
    from acs.analysis.disk import mu_upper_bound

    M = np.array(
        [
            [
                1.21216418 + 0.425172799j,
                -3.74765814e-17 - 1.15383793e-16j,
                1.00026202e-03 + 1.92337534e-03j,
            ],
            [
                3.09634724e-17 + 3.76864343e-17j,
                0.86456376 + 1.24315632j,
                9.24216807e-23 - 2.46287070e-19j,
            ],
            [
                -3.64106880e-04 - 1.91358329e-03j,
                -4.97595272e-19 + 5.68789092e-19j,
                0.867764545 + 1.25995838j,
            ],
        ]
    )
    mu, x = mu_upper_bound(M)
    assert np.all(np.isfinite(x))
    rho = np.max(np.abs(np.linalg.eigvals(M)))
    assert rho * (1 - 1e-12) <= mu <= np.linalg.norm(M, 2) * (1 + 1e-12)
