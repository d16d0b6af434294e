"""The campaign's fast path against the general one it replaces.

Oracle of :func:`acs.campaign.relin.fast_linear_model`:
:func:`acs.model.truncated_model.linear_model` (casadi Jacobians of the nonlinear
model, a Newton trim) on the same perturbed spacecraft.
Oracle of the fast analysis (:mod:`acs.campaign.margins`): the full :func:`analyse_loop`
path of ``Evaluator(analysis="full")``, which also relinearises with casadi.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from acs.campaign.perturb import hinge_angles, perturbed_spacecraft
from acs.campaign.relin import fast_linear_model
from acs.cli.campaign import load_evaluator
from acs.model.linearise import Reference
from acs.model.truncated_model import linear_model

ROOT = Path(__file__).resolve().parents[2]
BUNDLED = ROOT / "designs" / "campaigns" / "seed_pd_notch.toml"

#: wide perturbations: every spacecraft parameter kind, the array off its design angle
SAMPLES = (
    {"bus.mass_scale": 1.3, "bus.second_moment_scale.x": 0.9, "hinges.angle_deg": 73.0},
    {
        "bus.inertia_rotation_deg.z": 4.0,
        "bus.com_offset_m.y": 0.02,
        "appendages.freq_scale": 0.8,
        "appendages.damping_scale": 2.0,
        "appendages.mass_scale": 1.1,
        "hinges.angle_deg": -150.0,
    },
)


@pytest.fixture(scope="module")
def ev():
    return load_evaluator(str(BUNDLED))[1]


@pytest.mark.parametrize("values", SAMPLES)
def test_fast_relinearisation_equals_the_casadi_one(ev, values):
    spec = ev.design.spec
    moved = perturbed_spacecraft(ev.sc, values)
    angles = dict(spec.plant.hinge_angles)
    angles.update(hinge_angles(ev.sc, values))
    kw = dict(
        reference=spec.plant.reference,
        hinge_angles=angles,
        truncation=spec.plant.truncation,
        name=spec.name,
    )
    assert spec.plant.reference is Reference.INERTIAL  # the closed-form trim applies
    ref, _ = linear_model(moved, **kw)
    got = fast_linear_model(moved, **kw)
    # Same equations, two constructions (casadi AD of the nonlinear model against the
    # analytic jets): round-off of the assembly and of M^-1, 1e-12 of each matrix's norm.
    for m in "ABCD":
        a, b = np.asarray(getattr(ref.sys, m)), np.asarray(getattr(got.sys, m))
        assert a.shape == b.shape
        assert np.max(np.abs(a - b)) <= 1e-12 * max(np.max(np.abs(a)), 1.0), m
    for labels in ("state_labels", "input_labels", "output_labels"):
        assert getattr(ref.sys, labels) == getattr(got.sys, labels)
    # the trim: undeflected modes at the hinge angle, the hinge spring's holding torque
    np.testing.assert_allclose(got.trim.s0, ref.trim.s0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(got.trim.w0, ref.trim.w0, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(got.second_order.M, ref.second_order.M, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("values", SAMPLES)
def test_fast_margins_equal_the_full_analysis(ev, values):
    """Margin-only requirements (the flexible assessment is the same code on both paths):
    every value to 1e-9 relative and every verdict the same. Both paths refine each
    crossing and the minimum of |1 + L| on the loop function to ~1e-12 relative; the
    grids only bracket them, so a coarser grid changes the last digits only (1e-12 measured
    on 30 samples of the bundled campaign; 1e-9 leaves room for BLAS order)."""
    reqs = tuple(r for r in ev.requirements if r.id != "flex-gain")
    fast = replace(ev, requirements=reqs, analysis="fast")
    full = replace(ev, requirements=reqs, analysis="full")
    a, b = full.evaluate(values), fast.evaluate(values)
    assert a.keys() == b.keys() and len(a) == 1 + 2 * len(reqs)
    for k, v in a.items():
        if isinstance(v, float):
            assert b[k] == pytest.approx(v, rel=1e-9), k
        else:
            assert b[k] == v, k


@pytest.mark.slow
def test_fast_path_equals_the_full_one_on_campaign_samples(ev):
    """12 samples of the bundled campaign, every requirement (flexible included): values to
    1e-9 relative (as above), verdicts identical."""
    c = load_evaluator(str(BUNDLED))[0]
    full = replace(ev, analysis="full")
    for x in c.values(range(12)):
        v = dict(zip(c.names, map(float, x), strict=True))
        a, b = full.evaluate(v), ev.evaluate(v)
        for k, ref in a.items():
            if isinstance(ref, float):
                assert b[k] == pytest.approx(ref, rel=1e-9), (k, v)
            else:
                assert b[k] == ref, (k, v)


def test_an_unstable_sample_has_no_margins(ev):
    # a torque factor of 30 (+29.5 dB) on every axis, beyond the rigid gain margin: the
    # closed loop is unstable on both paths and no margin is reported
    v = {"actuator.torque_scale": 30.0}
    reqs = tuple(r for r in ev.requirements if r.id != "flex-gain")
    fast = replace(ev, requirements=reqs).evaluate(v)
    full = replace(ev, requirements=reqs, analysis="full").evaluate(v)
    assert fast == full
    assert fast["stable"] is False and fast["rigid-gm"] is None
