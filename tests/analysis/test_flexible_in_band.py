"""A sampled mode whose dispersion sweeps its alias through DC (issue 13): the loop "peak"
there is the rigid-body loop gain, not a resonance of the mode. The analysis says so
(``background_db``, ``modal_db``, ``in_band``), checked against python-control's ZOH
discretisation of the rigid body and of the moved mode alone (a second formulation: state
space, ``c2d``, polynomial evaluation) and against the closed form ``kp / (J w^2)``."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from acs.analysis import FeedbackLoop, ModeUncertainty, Stabilisation, flexible_modes
from tests.analysis.loops import named

DT = 0.1  # 10 Hz loop
J, KP, KD = 100.0, 4.0, 40.0
C = 0.05  # modal participation (1 / kg m^2)
ZETA = 0.005


def loop_and_parts(f_mode_hz: float):  # noqa: ANN201
    """Rigid body + one mode, continuous, under a discrete PD (backward-difference rate)."""
    s = ct.tf("s")
    wm = 2 * np.pi * f_mode_hz
    P = 1 / (J * s**2) + C / (s**2 + 2 * ZETA * wm * s + wm**2)
    K = ct.tf([KP + KD / DT, -KD / DT], [1.0, 0.0], DT)  # kp + kd (1 - 1/z) / dt
    loop = FeedbackLoop(named(P, ["T"], ["theta"], "flex"), named(K, ["theta"], ["T"], "pd"))
    return loop, K


def evaluate(sys: ct.LTI, omega: float) -> complex:
    return complex(sys(np.exp(1j * omega * DT)))


def test_alias_through_dc_is_the_rigid_body_gain_not_a_resonance() -> None:
    # 19.3 Hz +-20 % spans 15.4..23.2 Hz: the alias passes through DC at 20 Hz = 2 fs
    loop, K = loop_and_parts(19.3)
    unc = ModeUncertainty(freq_uncertainty=0.2, n_freq=9, n_zeta=2)
    (m,) = flexible_modes(loop, uncertainty=unc)
    pk = m.peak_case
    assert pk is not None and pk.peak_db == m.worst_peak_db
    assert m.kind is Stabilisation.PHASE and m.worst_peak_db > 40.0  # the misleading number
    assert m.in_band and pk.in_band
    w = pk.peak_omega
    assert w < 0.01 * 2 * np.pi  # within 0.01 Hz of DC
    s = ct.tf("s")
    rigid = ct.c2d(1 / (J * s**2), DT, "zoh")
    l_rigid = evaluate(K * rigid, w)
    # Second formulation: python-control's ZOH of the rigid body alone (tolerance 0.01 dB:
    # the mode's share, modal_db below, is > 40 dB under it, i.e. < 0.01 dB of effect).
    assert pk.background_db == pytest.approx(20 * np.log10(abs(l_rigid)), abs=1e-2)
    assert pk.peak_db == pytest.approx(pk.background_db, abs=1e-2)
    # Closed form: at w T << 1 the sampled PD on 1/(J s^2) is kp / (J w^2) (the rate term
    # kd w / kp ~ 1e-2 at these frequencies changes |l| by < 0.1 dB: tolerance 0.1 dB).
    assert pk.peak_db == pytest.approx(20 * np.log10(KP / (J * w**2)), abs=0.1)
    # The mode's own share: the moved mode alone, sampled by python-control (its numerator
    # is kept when it moves: C / (s^2 + 2 zeta' w' s + w'^2)); tolerance 0.01 dB.
    wn, zn = pk.natural_omega, pk.zeta
    mode = ct.c2d(C / (s**2 + 2 * zn * wn * s + wn**2), DT, "zoh")
    assert pk.modal_db == pytest.approx(20 * np.log10(abs(evaluate(K * mode, w))), abs=1e-2)
    assert pk.modal_db < pk.background_db - 40.0


def test_a_resonance_above_the_bandwidth_is_not_in_band() -> None:
    # 3.3 Hz +-20 % stays within 2.6..4.0 Hz: below Nyquist, far above the 0.03 Hz crossover
    loop, K = loop_and_parts(3.3)
    (m,) = flexible_modes(loop, uncertainty=ModeUncertainty(n_freq=5, n_zeta=2))
    pk = m.peak_case
    assert pk is not None and not m.in_band
    s = ct.tf("s")
    l_rigid = evaluate(K * ct.c2d(1 / (J * s**2), DT, "zoh"), pk.peak_omega)
    assert pk.background_db == pytest.approx(20 * np.log10(abs(l_rigid)), abs=1e-2)
    # away from DC the peak is the mode's own resonance: the sum of the two shares
    wn, zn = pk.natural_omega, pk.zeta
    l_mode = evaluate(K * ct.c2d(C / (s**2 + 2 * zn * wn * s + wn**2), DT, "zoh"), pk.peak_omega)
    assert pk.modal_db == pytest.approx(20 * np.log10(abs(l_mode)), abs=1e-2)
    assert pk.peak_db == pytest.approx(20 * np.log10(abs(l_rigid + l_mode)), abs=1e-2)


def test_loop_at_a_time_change_is_the_difference_without_cancellation() -> None:
    """The mode's share of a loop-at-a-time gain (3 channels, others closed) against the
    plain difference of two loop_at_a_time evaluations, for a share of moderate size (the
    difference loses nothing there: rtol 1e-9) and, scaled by 1e-9, against the central
    difference derivative along it (step 1e-4: O(1e-8) relative error; the share's own
    quadratic term is 1e-9 smaller: rtol 1e-6)."""
    from acs.analysis.flexible import _loop_at_a_time_change
    from acs.analysis.loop import loop_at_a_time

    rng = np.random.default_rng(5)
    L0 = rng.normal(size=(3, 3)) + 1j * rng.normal(size=(3, 3)) + 3 * np.eye(3)
    dL = 0.3 * (rng.normal(size=(3, 3)) + 1j * rng.normal(size=(3, 3)))
    for i in range(3):
        plain = loop_at_a_time((L0 + dL)[None], i)[0] - loop_at_a_time(L0[None], i)[0]
        assert _loop_at_a_time_change(L0, dL, i) == pytest.approx(plain, rel=1e-9)
        tiny = _loop_at_a_time_change(L0, 1e-9 * dL, i)
        h = 1e-4
        up = loop_at_a_time((L0 + h * dL)[None], i)[0]
        down = loop_at_a_time((L0 - h * dL)[None], i)[0]
        assert tiny == pytest.approx(1e-9 * (up - down) / (2 * h), rel=1e-6)
