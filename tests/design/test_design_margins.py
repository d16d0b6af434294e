"""Each bundled design meets every one of its loop requirements on the truncated linear plant
it was designed on, sampled and delayed as designed (the scenario requirements are flown in
test_flight.py; acs report/check evaluate both). Evaluation: acs.review.requirements (its
closed-form tests are in tests/review)."""

from __future__ import annotations

from pathlib import Path

import pytest

from acs.io.design_file import load_design
from acs.io.model_file import load_model
from acs.review.review import ReviewSettings, review_design

DESIGNS = sorted((Path(__file__).resolve().parents[2] / "designs").glob("*.toml"))
LOOP_ONLY = ReviewSettings(
    full_model=False, hinge_sweep=False, dispersion_sweep=(), step_deg=0.0, fly=False
)


@pytest.mark.parametrize("path", DESIGNS, ids=[p.stem for p in DESIGNS])
def test_design_meets_its_loop_requirements(path: Path) -> None:
    spec = load_design(path)
    review = review_design(spec, load_model(spec.model_path), settings=LOOP_ONLY)
    assert review.analysis.stability.stable, review.analysis.message
    loop_reqs = [r for r in spec.requirements if r.quantity.context == "loop"]
    assert len(review.requirements) == len(loop_reqs) >= 4
    for r in review.requirements:
        assert r.passed, r.message
