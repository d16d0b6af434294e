"""Classical margins against closed forms and ``control.stability_margins``."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
from scipy.optimize import brentq

from acs.analysis import AnalysisSettings, FeedbackLoop, LoopPoint, analyse_loop
from acs.analysis.margins import classical_margins, wrap_deg
from tests.analysis.loops import KD, KP, J, named, rigid_pd, rigid_pd_crossover, siso

NO_FLEX = AnalysisSettings(flexible=None)


def margins_of(loop: FeedbackLoop, channel: int = 0, at: LoopPoint = LoopPoint.INPUT):
    a = analyse_loop(loop, settings=NO_FLEX)
    assert a.stability.stable, a.message
    return a.at(at).channels[channel].classical


def test_pd_on_rigid_double_integrator():
    cm = margins_of(rigid_pd())
    wc, pm = rigid_pd_crossover()
    assert len(cm.gain_crossings) == 1
    assert cm.phase_margin_omega == pytest.approx(wc, rel=1e-12)
    assert cm.phase_margin_deg == pytest.approx(np.degrees(pm), rel=1e-12)
    assert cm.delay_margin == pytest.approx(pm / wc, rel=1e-12)  # DM = PM / w_c
    assert cm.gain_margin_db == np.inf and cm.gain_reduction_margin_db == -np.inf
    assert cm.phase_crossings == ()
    # |1 + L|^2 = 1 + (kd^2/J^2 - 2 kp/J)/w^2 + (kp/J)^2/w^4 > 1: the infimum 1 is at w -> inf.
    assert cm.modulus_margin == 1.0 and cm.modulus_margin_omega == np.inf


def test_first_order_plus_exact_delay():
    k, T, tau = 4.0, 1.0, 0.1
    cm = margins_of(siso(ct.tf(k, [T, 1.0]), delay=tau))
    wc = np.sqrt(k**2 - 1.0) / T
    pm = np.pi - np.arctan(wc * T) - wc * tau
    wp = brentq(lambda w: np.arctan(w * T) + w * tau - np.pi, 1.0, 100.0, xtol=1e-15)
    gm_db = 20 * np.log10(np.sqrt(1.0 + (wp * T) ** 2) / k)
    assert cm.phase_margin_omega == pytest.approx(wc, rel=1e-12)
    assert np.radians(cm.phase_margin_deg) == pytest.approx(pm, rel=1e-12)
    assert cm.delay_margin == pytest.approx(pm / wc, rel=1e-12)
    assert cm.gain_margin_omega == pytest.approx(wp, rel=1e-10)
    assert cm.gain_margin_db == pytest.approx(gm_db, rel=1e-10)
    # Every further phase crossing (the delay keeps turning the phase) is listed, by frequency.
    assert [c.omega for c in cm.phase_crossings] == sorted(c.omega for c in cm.phase_crossings)
    assert len(cm.phase_crossings) > 3


@pytest.mark.parametrize("factor, stable", [(0.98, True), (1.02, False)])
def test_delay_margin_is_where_the_closed_loop_goes_unstable(factor, stable):
    """The closed loop with the extra delay (Pade 8 for the poles) flips at the margin."""
    k, T, tau = 4.0, 1.0, 0.1
    dm = margins_of(siso(ct.tf(k, [T, 1.0]), delay=tau)).delay_margin
    loop = siso(ct.tf(k, [T, 1.0]), delay=tau + factor * dm)
    assert loop.stability().stable is stable


@pytest.mark.parametrize("factor, stable", [(0.99, True), (1.01, False)])
def test_gain_margin_is_where_the_closed_loop_goes_unstable(factor, stable):
    k, T, tau = 4.0, 1.0, 0.1
    gm = 10 ** (margins_of(siso(ct.tf(k, [T, 1.0]), delay=tau)).gain_margin_db / 20)
    assert siso(ct.tf(factor * gm * k, [T, 1.0]), delay=tau).stability().stable is stable


def test_sampled_integrator_closed_form():
    """L(z) = k T / (z - 1): |L| = kT / (2 sin(wT/2)), arg L = -(pi/2 + wT/2)."""
    k, T = 5.0, 0.1
    cm = margins_of(siso(ct.tf([k * T], [1.0, -1.0], T)))
    wc = 2.0 / T * np.arcsin(k * T / 2.0)
    pm = np.pi / 2 - wc * T / 2
    assert cm.phase_margin_omega == pytest.approx(wc, rel=1e-12)
    assert np.radians(cm.phase_margin_deg) == pytest.approx(pm, rel=1e-12)
    assert cm.delay_margin == pytest.approx(pm / wc, rel=1e-12)
    # Phase crossover exactly at the Nyquist frequency, GM = 2 / (k T).
    assert cm.gain_margin_omega == pytest.approx(np.pi / T, rel=1e-12)
    assert cm.gain_margin_db == pytest.approx(20 * np.log10(2 / (k * T)), rel=1e-12)


@pytest.mark.parametrize("samples, stable", [(2, True), (3, False)])
def test_sampled_delay_margin_against_closed_loop_poles(samples, stable):
    k, T = 5.0, 0.1
    L = ct.tf([k * T], [1.0, -1.0], T)
    dm = margins_of(siso(L)).delay_margin  # 0.26 s = 2.6 samples
    assert 2 * T < dm < 3 * T
    assert siso(L, delay=samples * T).stability().stable is stable


def test_sampled_design_route_matches_control():
    """Continuous plant + discrete controller: the plant is ZOH-sampled; python-control's
    phase margin of the same discrete loop agrees. Its gain margin does not apply: with the
    double integrator the phase tends to -180 deg at DC and ``stability_margins`` reports a
    spurious crossing at 4.5e-6 rad/s (gain margin -183 dB). The true one is at the Nyquist
    frequency: ``L(-1) = -0.1``, and ``k = 10`` puts a closed-loop pole on ``z = -1``."""
    dt = 0.5
    P = ct.ss(
        [[0, 1], [0, 0]],
        [[0], [1 / J]],
        np.eye(2),
        0,
        inputs=["T_x"],
        outputs=["theta_x", "omega_x"],
        name="rigid",
    )
    K = ct.ss([], [], [], [[KP, KD]], dt, inputs=["theta_x", "omega_x"], outputs=["T_x"])
    loop = FeedbackLoop(P, K)
    assert loop.sampling == "zoh" and loop.dt == dt
    cm = margins_of(loop)
    Ld = ct.tf(ct.ss(K) * ct.sample_system(P, dt, method="zoh"))
    gm, pm, sm, wpc, wgc, wms = ct.stability_margins(Ld, method="poly")
    assert cm.phase_margin_deg == pytest.approx(pm, rel=1e-9)
    assert cm.phase_margin_omega == pytest.approx(wgc, rel=1e-9)
    assert wpc < 1e-5 and 20 * np.log10(gm) < -150  # python-control's spurious DC crossing
    assert cm.gain_margin_omega == pytest.approx(np.pi / dt, rel=1e-12)
    assert cm.gain_margin_db == pytest.approx(20.0, rel=1e-12)
    num, den = np.asarray(Ld.num[0][0]), np.asarray(Ld.den[0][0])
    poles = np.roots(np.polyadd(den, 10.0 * num))
    assert np.min(np.abs(poles + 1.0)) < 1e-12
    assert cm.modulus_margin == pytest.approx(sm, rel=1e-9)


def test_against_control_stability_margins_third_order():
    L = ct.tf(25, [1, 10, 10, 10])
    cm = margins_of(siso(L))
    gm, pm, sm, wpc, wgc, wms = ct.stability_margins(L)
    assert cm.gain_margin_db == pytest.approx(20 * np.log10(gm), rel=1e-12)
    assert cm.gain_margin_omega == pytest.approx(wpc, rel=1e-12)
    assert cm.phase_margin_deg == pytest.approx(pm, rel=1e-12)
    assert cm.phase_margin_omega == pytest.approx(wgc, rel=1e-12)
    assert cm.modulus_margin == pytest.approx(sm, rel=1e-9)
    assert cm.modulus_margin_omega == pytest.approx(wms, rel=1e-5)


def test_every_crossing_of_a_flexible_loop_against_control():
    """Seiler et al. (2020), second SISO example: a lightly damped mode at 10 rad/s; every
    gain and phase crossing against python-control's polynomial roots (returnall)."""
    s = ct.tf("s")
    L = 6.25 * (s + 3) * (s + 5) / (s * (s + 1) ** 2 * (s**2 + 0.18 * s + 100))
    cm = margins_of(siso(L))
    gm, pm, sm, wpc, wgc, wms = ct.stability_margins(L, returnall=True)
    np.testing.assert_allclose([c.omega for c in cm.gain_crossings], np.sort(wgc), rtol=1e-10)
    order = np.argsort(wgc)
    np.testing.assert_allclose(
        [c.phase_margin_deg for c in cm.gain_crossings], wrap_deg(np.asarray(pm)[order]), rtol=1e-9
    )
    got = sorted((c.omega, c.margin_db) for c in cm.phase_crossings)
    want = sorted((w, 20 * np.log10(g)) for w, g in zip(wpc, gm, strict=True) if w > 0)
    np.testing.assert_allclose(np.array(got), np.array(want), rtol=1e-9)
    # The phase crossing next to the 10 rad/s mode (9.25 dB) sets the gain margin; no gain
    # reduction destabilises (the integrator keeps the phase above -180 deg below it).
    assert cm.gain_margin_db == pytest.approx(9.2517, abs=1e-4)
    assert cm.gain_margin_omega == pytest.approx(9.9439, abs=1e-4)
    assert cm.gain_reduction_margin_db == -np.inf


def test_margins_function_on_a_callable():
    """The core works on any frequency-response function, e.g. an analytic one."""
    k, tau = 2.0, 0.05

    def f(w):
        return k / (1j * w) * np.exp(-1j * w * tau)

    cm = classical_margins(f, np.logspace(-2, 3, 400), name="integrator+delay")
    assert cm.phase_margin_omega == pytest.approx(k, rel=1e-12)
    assert cm.phase_margin_deg == pytest.approx(90.0 - np.degrees(k * tau), rel=1e-12)
    assert cm.gain_margin_omega == pytest.approx(np.pi / 2 / tau, rel=1e-12)
    assert cm.gain_margin_db == pytest.approx(-20 * np.log10(k * 2 * tau / np.pi), rel=1e-12)


def test_loop_at_output_of_rigid_pd():
    """Broken at the attitude sensor with the rate loop closed: l = kp / (J s^2 + kd s)."""
    cm = margins_of(rigid_pd(), channel=0, at=LoopPoint.OUTPUT)
    # |kp| = w |J j w + kd|  ->  J^2 w^4 + kd^2 w^2 - kp^2 = 0
    wc = np.sqrt((-(KD**2) + np.sqrt(KD**4 + 4 * J**2 * KP**2)) / (2 * J**2))
    pm = np.pi / 2 - np.arctan(J * wc / KD)
    assert cm.phase_margin_omega == pytest.approx(wc, rel=1e-12)
    assert np.radians(cm.phase_margin_deg) == pytest.approx(pm, rel=1e-12)


def test_named_helper_keeps_signal_names():
    sys = named(ct.tf(1, [1, 1]), ["a"], ["b"], "n")
    assert sys.input_labels == ["a"] and sys.output_labels == ["b"]


@pytest.mark.parametrize("factor, stable", [(1.01, True), (0.99, False)])
def test_gain_reduction_margin_of_a_conditionally_stable_loop(factor, stable):
    """L = 10 (s+1)^2 / (s^3 (0.05 s + 1)) is stable but goes unstable if its gain drops:
    the lower gain margin (dB < 0) is where the closed loop flips."""
    s = ct.tf("s")
    L = 10 * (s + 1) ** 2 / (s**3 * (0.05 * s + 1))
    cm = margins_of(siso(L))
    assert cm.gain_margin_db == np.inf and cm.gain_reduction_margin_db < 0
    gm, pm, sm, wpc, wgc, wms = ct.stability_margins(L, returnall=True)
    i = int(np.argmin(np.abs(wpc - cm.gain_reduction_omega)))
    assert cm.gain_reduction_margin_db == pytest.approx(20 * np.log10(gm[i]), rel=1e-10)
    k = 10 ** (cm.gain_reduction_margin_db / 20)
    assert siso(factor * k * L).stability().stable is stable


def test_phase_crossing_at_an_end_point_rounded_to_opposite_signs():
    """A sampled loop is real at the Nyquist frequency: Im L there is round-off, and the grid
    (vectorised) and the refinement (scalar) evaluations may round it to opposite signs. The
    crossing is then the end point itself, not a root-finding error (tutorial LQG design)."""
    from acs.analysis.margins import phase_crossings

    a, b = 30.4, 31.4

    def f(w):  # -2 + j Im: Im falls linearly to +1e-17 at b (scalar rounding)
        w = np.asarray(w, float)
        return -2.0 + 1j * (0.1 * (b - w) / (b - a) + 1e-17)

    omega = np.array([a, b])
    L = np.array([-2.0 + 0.1j, -2.0 - 1e-17j])  # the grid rounded Im L(b) negative
    listed, faint = phase_crossings(f, omega, L)
    assert faint == []
    assert len(listed) == 1
    # Closed form: the crossing is at b where |L| = 2, a gain margin of -20 log10 2 dB.
    assert listed[0].omega == b
    assert listed[0].margin_db == pytest.approx(-20 * np.log10(2.0), rel=1e-12)
