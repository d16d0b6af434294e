"""Flexible-mode stabilisation over frequency and damping uncertainty, with worst case."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from acs.analysis import ModeUncertainty, Stabilisation, flexible_modes
from acs.errors import AcsInputError
from tests.analysis.loops import lightly_damped


def perturbed_tf(wm: float, zeta: float, c: float, tau: float = 0.02) -> ct.TransferFunction:
    s = ct.tf("s")
    return ct.tf([1.4, 1.0], [tau, 1.0]) * (1 / s**2 + c / (s**2 + 2 * zeta * wm * s + wm**2))


def local_peak_db(L: ct.TransferFunction, wm: float, zeta: float) -> float:
    """Resonance peak: max |L| within 5 zeta wm of the mode, dense evaluation."""
    w = np.linspace(wm * (1 - 5 * zeta), wm * (1 + 5 * zeta), 200001)
    return float(20 * np.log10(np.max(np.abs(L(1j * w)))))


def test_phase_stabilised_mode_worst_case_named_and_checked():
    loop, _, wm, _ = lightly_damped()
    unc = ModeUncertainty(freq_uncertainty=0.2, n_freq=5, n_zeta=3)
    (m,) = flexible_modes(loop, uncertainty=unc)
    assert m.mode.omega == pytest.approx(wm, rel=1e-10) and m.mode.zeta == pytest.approx(0.001)
    assert m.kind is Stabilisation.PHASE
    assert m.zeta_range == pytest.approx((0.0005, 0.001))
    # Nominal peak against a dense evaluation of the exact transfer function.
    assert m.nominal.peak_db == pytest.approx(
        local_peak_db(perturbed_tf(wm, 0.001, 0.06), wm, 0.001), abs=2e-3
    )
    # The peak grows as the mode moves down (|K| c / (2 zeta w^2) ~ 1 / (zeta w)) and its
    # damping drops: the worst peak is the low-frequency, low-damping corner.
    worst = max(
        (local_peak_db(perturbed_tf(wm * k, z, 0.06), wm * k, z), k, z)
        for k in np.linspace(0.8, 1.2, 5)
        for z in np.linspace(0.0005, 0.001, 3)
    )
    assert m.worst_peak_db == pytest.approx(worst[0], abs=2e-3)
    # Phase margin of the 0 dB crossings near the mode over all cases, against
    # python-control's polynomial roots of every case.
    pms = []
    for k in np.linspace(0.8, 1.2, 5):
        for z in np.linspace(0.0005, 0.001, 3):
            _, pm, _, _, wgc, _ = ct.stability_margins(
                perturbed_tf(wm * k, z, 0.06), returnall=True
            )
            near = np.abs(wgc / (wm * k) - 1) < 0.1
            pms += list(np.abs(pm[near]))
    assert m.worst_phase_margin_deg == pytest.approx(min(pms), abs=1e-6)
    assert m.worst_case.phase_margin_deg == m.worst_phase_margin_deg
    assert m.worst_case.channel == "T"


def test_gain_stabilised_mode_reports_its_attenuation():
    loop, _, wm, _ = lightly_damped(c=0.001, zeta=0.005)
    (m,) = flexible_modes(loop, uncertainty=ModeUncertainty(n_freq=5, n_zeta=2))
    assert m.kind is Stabilisation.GAIN and m.worst_phase_margin_deg is None
    worst = max(
        local_peak_db(perturbed_tf(wm * k, z, 0.001), wm * k, z)
        for k in np.linspace(0.8, 1.2, 5)
        for z in (0.0025, 0.005)
    )
    assert m.attenuation_db == pytest.approx(-worst, abs=2e-3)
    assert m.attenuation_db > 6.0
    assert m.worst_case.freq_scale == pytest.approx(0.8)
    assert m.worst_case.zeta == pytest.approx(0.0025, rel=1e-9)


def test_absolute_damping_range():
    loop, _, _, _ = lightly_damped(c=0.001, zeta=0.005)
    (m,) = flexible_modes(
        loop, uncertainty=ModeUncertainty(zeta_range=(0.001, 0.01), n_freq=3, n_zeta=2)
    )
    assert m.zeta_range == (0.001, 0.01) and m.worst_case.zeta == pytest.approx(0.001)


def test_single_damping_case_is_the_stated_one_not_the_nominal():
    """n_zeta = 1 assesses the lower end of the stated damping range: with the damping
    halved the peak is the closed-form one at zeta/2 (it used the nominal damping, ignoring
    the range: the review's half-damping dispersion was 6-8 dB optimistic)."""
    loop, _, wm, _ = lightly_damped(c=0.001, zeta=0.005)
    unc = ModeUncertainty(zeta_scale=(0.5, 0.5), n_freq=5, n_zeta=1)
    (m,) = flexible_modes(loop, uncertainty=unc)
    assert m.worst_case.zeta == pytest.approx(0.0025, rel=1e-9)
    worst = max(
        local_peak_db(perturbed_tf(wm * k, 0.0025, 0.001), wm * k, 0.0025)
        for k in np.linspace(0.8, 1.2, 5)
    )
    assert m.attenuation_db == pytest.approx(-worst, abs=2e-3)  # as the n_zeta = 2 test
    # a second formulation: the same single damping as a two-point range of equal ends
    (m2,) = flexible_modes(
        loop,
        uncertainty=ModeUncertainty(zeta_range=(0.0025, 0.0025), n_freq=5, n_zeta=2),
    )
    assert m.attenuation_db == pytest.approx(m2.attenuation_db, abs=1e-12)


@pytest.mark.parametrize(
    "kw, msg",
    [
        ({"freq_uncertainty": 1.5}, "freq_uncertainty"),
        ({"zeta_range": (0.02, 0.01)}, "zeta_range"),
        ({"zeta_range": (0.1, 1.2)}, "zeta_range"),
        ({"n_freq": 0}, "n_freq"),
        ({"window": 0.0}, "window"),
    ],
)
def test_uncertainty_validation(kw, msg):
    with pytest.raises(AcsInputError, match=msg):
        ModeUncertainty(**kw)
