"""Bounded automatic notch placement (acs.design.placement, issue 10).

The reproduction: the seed satellite's PD + notch design at 0.04 Hz bandwidth (the bundled
design has 0.025 Hz) used to get a "notch" of Q 0.039 on axis z (1.06 Hz) costing 47 deg of
phase at crossover (rigid PM 6.7 deg against the design's 30 deg). The placement now keeps
every automatic notch's Q within [min_q, max_q] and the lag of one axis's automatic notches at
the crossover within max_phase_cost_deg, and warns when a mode is left short of the target.

Phase oracle: the discrete notch's response at the crossover evaluated directly -- the
continuous notch polynomial with the Tustin substitution ``s = c (z - 1) / (z + 1)`` at
``z = exp(j w dt)`` in complex arithmetic (no atan formula, no biquad coefficients).
"""

from __future__ import annotations

import cmath
import math

import numpy as np
import pytest

from acs.design.controller_design import design
from acs.design.errors import DesignError
from acs.design.filters import FilterChain, Notch, butterworth_rolloff
from acs.design.pid import PdGains, rigid_margins
from acs.design.placement import (
    ModeAction,
    NotchPolicy,
    bounded_zeta_p,
    notch_lag_deg,
    place_notches,
)
from acs.io.design_file import load_design
from acs.io.model_file import load_model
from tests.design.degenerate_notch import write_degenerate

DT, TAU = 0.1, 0.02


def direct_lag_deg(n: Notch, f_hz: float, dt: float) -> float:
    """Lag (deg) of the prewarped Tustin image of ``n`` at ``f_hz``, by direct evaluation."""
    w0 = 2 * math.pi * n.freq_hz
    c = w0 / math.tan(w0 * dt / 2)
    z = cmath.exp(1j * 2 * math.pi * f_hz * dt)
    s = c * (z - 1) / (z + 1)
    h = (s * s + 2 * n.zeta_z * w0 * s + w0 * w0) / (s * s + 2 * n.zeta_p * w0 * s + w0 * w0)
    return -math.degrees(cmath.phase(h))


def _place(plant, bw: float, policy: NotchPolicy):  # noqa: ANN001, ANN202
    g = PdGains.uniform(bandwidth_hz=bw, zeta=0.8)
    chain = FilterChain(sections=butterworth_rolloff(0.45))
    fc = max(rigid_margins(g, ax, filters=chain, dt=DT, delay=TAU).crossover_hz for ax in range(3))
    pl = place_notches(
        plant, g, base=(chain,) * 3, J_dec=plant.J, dt=DT, delay=TAU, crossover_hz=fc, policy=policy
    )
    return pl, fc


SEED_POLICY = NotchPolicy(margin_db=6.5, depth_db=30.0, min_participation=1e-3)


def test_degenerate_notch_is_bounded_and_reported(seed_plant) -> None:  # noqa: ANN001
    policy = SEED_POLICY
    pl, fc = _place(seed_plant, 0.04, policy)
    notches = [n for ch in pl.chains for n in ch.notches]
    assert notches
    for n in notches:
        # Notch.q from the -3 dB points (band_hz), a second formulation of the Q the
        # bound was set through (zeta_p = 1 / (2 Q sqrt(1 - 2 r^2))): 1e-9 relative
        assert policy.min_q * (1 - 1e-9) <= n.q <= policy.max_q * (1 + 1e-9)
    for ch in pl.chains:
        lag = sum(direct_lag_deg(n, fc, DT) for n in ch.notches)
        # the budget is met at the crossover the placement was given; 1e-9 deg: rounding
        assert lag <= policy.max_phase_cost_deg + 1e-9
        # and the module's closed form agrees with the direct evaluation (rounding only)
        for n in ch.notches:
            assert notch_lag_deg(n, fc, DT) == pytest.approx(direct_lag_deg(n, fc, DT), abs=1e-9)
    short = [t for t in pl.treatments if t.action is ModeAction.BOUNDED]
    assert short, "the 0.835 Hz mode on y cannot reach -6.5 dB within 10 deg of lag"
    assert len(pl.warnings) == len(short)
    for t, w in zip(short, pl.warnings, strict=True):
        assert t.peak_db + policy.margin_db > 0  # the target really is missed
        assert f"mode {t.mode + 1} " in w and f"axis {'xyz'[t.axis]}" in w
        assert "<= -6.5 dB" in w and f"achieved {t.peak_db:+.1f} dB" in w


def test_the_unbounded_placement_was_degenerate(seed_plant) -> None:  # noqa: ANN001
    """With the bounds opened (Q down to 1e-3, 89 deg of lag) the old degenerate notch
    comes back: the bounds, not a changed algorithm, remove it."""
    open_policy = NotchPolicy(
        margin_db=6.5, depth_db=30.0, min_participation=1e-3, min_q=1e-3, max_phase_cost_deg=89
    )
    pl, fc = _place(seed_plant, 0.04, open_policy)
    worst = max(
        (n for ch in pl.chains for n in ch.notches), key=lambda n: direct_lag_deg(n, fc, DT)
    )
    assert worst.q < 0.1 and direct_lag_deg(worst, fc, DT) > 30.0


def test_bundled_bandwidth_unchanged_by_the_bounds(seed_plant) -> None:  # noqa: ANN001
    """At the bundled 0.025 Hz the widest notch (Q 0.31, ~9 deg) is inside the bounds: the
    placement equals the unbounded one exactly."""
    wide = NotchPolicy(
        margin_db=6.5,
        depth_db=30.0,
        min_participation=1e-3,
        min_q=1e-3,
        max_q=1e6,
        max_phase_cost_deg=89,
    )
    a, _ = _place(seed_plant, 0.025, SEED_POLICY)
    b, _ = _place(seed_plant, 0.025, wide)
    assert a.chains == b.chains and not a.warnings


@pytest.mark.parametrize(
    ("f0", "fc", "depth_db", "budget"),
    [
        (0.835, 0.042, 30.0, 10.0),
        (1.06, 0.068, 20.0, 5.0),
        (3.0, 0.05, 60.0, 20.0),
        (0.5, 0.09, 6.0, 8.0),
        (2.0, 0.04, math.inf, 10.0),
    ],
)
def test_phase_bound_closed_form_against_direct_evaluation(
    f0: float, fc: float, depth_db: float, budget: float
) -> None:
    r = 0.0 if math.isinf(depth_db) else 10 ** (-depth_db / 20)
    lo, hi = bounded_zeta_p(
        f0, r, crossover_hz=fc, dt=DT, min_q=1e-6, max_q=1e6, max_lag_deg=budget
    )
    n = Notch.from_damping(f0, zeta_z=r * hi, zeta_p=hi)
    # at the bound the lag is the budget (1e-9 deg: rounding of the closed-form root) ...
    assert direct_lag_deg(n, fc, DT) == pytest.approx(budget, abs=1e-9)
    # ... and it is the first crossing: every narrower notch lags less (brute force)
    for zp in np.linspace(1e-4, 1.0, 200) * hi:
        m = Notch.from_damping(f0, zeta_z=r * zp, zeta_p=zp)
        assert direct_lag_deg(m, fc, DT) <= budget + 1e-9
    # the Q bounds map to zeta_p through Notch.q (its -3 dB points)
    lo2, hi2 = bounded_zeta_p(f0, r, crossover_hz=fc, dt=DT, min_q=0.25, max_q=50, max_lag_deg=89.0)
    if depth_db > 3.1:
        assert Notch.from_damping(f0, zeta_z=r * lo2, zeta_p=lo2).q == pytest.approx(50, rel=1e-9)


def test_spent_budget_places_no_notch_and_says_so(seed_plant) -> None:  # noqa: ANN001
    policy = NotchPolicy(
        margin_db=6.5, depth_db=30.0, min_participation=1e-3, max_phase_cost_deg=0.01
    )
    pl, fc = _place(seed_plant, 0.04, policy)
    for ch in pl.chains:
        assert sum(direct_lag_deg(n, fc, DT) for n in ch.notches) <= 0.01 + 1e-9
    assert any("no notch" in w for w in pl.warnings)


def test_exactly_narrow_notches_are_widened_to_max_q(seed_plant) -> None:  # noqa: ANN001
    """No dispersion (band +-2 %) and a low max_q: every notch is at most max_q."""
    policy = NotchPolicy(
        uncertainty=0.0, margin_db=6.5, depth_db=30.0, min_participation=1e-3, max_q=3.0
    )
    pl, _ = _place(seed_plant, 0.025, policy)
    notches = [n for ch in pl.chains for n in ch.notches]
    assert notches and all(n.q <= 3.0 * (1 + 1e-9) for n in notches)


@pytest.mark.parametrize(
    "kw",
    [
        {"min_q": 0.0},
        {"min_q": 5.0, "max_q": 2.0},
        {"max_phase_cost_deg": 90.0},
        {"max_phase_cost_deg": 0.0},
        {"depth_db": 3.0, "margin_db": 1.0},
    ],
)
def test_policy_bounds_validated(kw: dict[str, float]) -> None:
    with pytest.raises(DesignError):
        NotchPolicy(**kw)


def test_design_carries_the_placement_warning(tmp_path) -> None:  # noqa: ANN001
    spec = load_design(write_degenerate(tmp_path))
    d = design(spec, load_model(spec.model_path))
    assert any(w.startswith("notch placement: mode 5 (0.835") for w in d.warnings)
