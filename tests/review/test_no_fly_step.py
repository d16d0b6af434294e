"""``acs report --no-fly`` flies nothing: the step comparison is the linear response alone
(issue 16: the nonlinear step on the full model was 838 of 886 s at 200 modes), and the
parallel review (acs.forked) gives the serial review's numbers."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import acs.review.review as rv
from acs.design.controller_design import design
from acs.io.design_file import load_design
from acs.io.model_file import load_model

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def seed():  # noqa: ANN201
    spec = load_design(ROOT / "designs" / "seed_pd_notch.toml")
    sc = load_model(spec.model_path)
    return spec, sc, design(spec, sc)


def test_no_fly_step_is_linear_only(seed, monkeypatch) -> None:  # noqa: ANN001
    spec, sc, d = seed

    def no_flight(*a, **k):  # noqa: ANN002, ANN003, ANN202
        raise AssertionError("a nonlinear simulation ran with fly=False")

    monkeypatch.setattr(rv, "simulate_closed_loop", no_flight)
    plant = d.continuous_loop_plant()
    loop = rv.design_loop(d, plant, d.plant.dispersion_shares())
    s = rv.ReviewSettings(fly=False)
    step = rv._step(d, sc, loop, list(plant.state_labels), s)
    assert len(step.responses) == 1
    lin = step.responses[0]
    assert lin.label.startswith("linear")
    # closed form: at t = 0 the attitude error is minus the step (an initial condition),
    # exact up to the deg conversion's rounding (1e-12 relative)
    want = -math.radians(s.step_deg) * rv.STEP_AXIS * 180.0 / math.pi
    np.testing.assert_allclose(lin.y[0], want, rtol=1e-12, atol=0.0)
    assert lin.t[-1] == pytest.approx(s.step_duration_s, rel=1e-12)


@pytest.mark.slow  # two reviews with the full model: ~30 s quiet
def test_parallel_review_equals_serial(seed, monkeypatch) -> None:  # noqa: ANN001
    """The forked stages (full model, dispersion sweep) give the serial numbers, bit for
    bit: the second formulation here is the same review with ACS_PARALLEL=0."""
    from acs.review.document import review_document

    spec, sc, d = seed
    s = rv.ReviewSettings(
        hinge_sweep=False, dispersion_sweep=((0.9, 1.0),), step_deg=0.0, fly=False
    )
    par = review_document(
        rv.review_design(spec, sc, settings=s, designed=d), version="x", inputs={}
    )
    monkeypatch.setenv("ACS_PARALLEL", "0")
    ser = review_document(
        rv.review_design(spec, sc, settings=s, designed=d), version="x", inputs={}
    )
    import sys

    sys.path.insert(0, str(ROOT / "tests" / "benchmarks"))
    from compare_margins import differences

    assert differences(ser, par) == []
