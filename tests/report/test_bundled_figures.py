"""Figure acceptance on every bundled design (issue 13): each figure of the report has a
title, unit labels, a legend and no overlapping texts; the frequency plots follow the
frequency-range rule (a decade below the lowest crossover to 1.25 x the highest kept mode or
Nyquist, whichever is lower) and the magnitude clip. One review per design (no flights, no
full model, three hinge angles): slow."""

from __future__ import annotations

from pathlib import Path

import pytest

from acs.analysis import LoopPoint
from acs.cli.reviewing import load_spec, review_spec
from acs.report.figures import review_figures
from acs.review.review import ReviewSettings
from tests.plotting.figure_rules import check_frequency_axis, check_magnitude_axis, check_readable

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
DESIGNS = sorted((ROOT / "designs").glob("*.toml"))
SETTINGS = ReviewSettings(
    full_model=False, hinge_sweep_deg=(-90.0, 0.0, 90.0), dispersion_sweep=(), step_deg=0.1
)
HZ = 1 / (2 * 3.141592653589793)
FREQ = {
    "bode_input": LoopPoint.INPUT,
    "bode_output": LoopPoint.OUTPUT,
    "sensitivity_input": LoopPoint.INPUT,
    "singular_values_input": LoopPoint.INPUT,
    "disk_margins_input": LoopPoint.INPUT,
}


@pytest.mark.parametrize("path", DESIGNS, ids=[p.stem for p in DESIGNS])
def test_every_figure_of_a_bundled_design(path: Path) -> None:
    review, _ = review_spec(load_spec(path, need_requirements=True), fly=False, settings=SETTINGS)
    a = review.analysis
    figs = review_figures(review)
    kinds = {f.name for f in figs}
    assert {
        "bode_input",
        "nichols_input",
        "nyquist_input",
        "disk_margins_input",
        "poles",
        "root_locus",
        "step_linear_nonlinear",
    } <= kinds
    for f in figs:
        check_readable(f.figure)
        if f.name in FREQ:
            check_frequency_axis(f.figure, a, a.at(FREQ[f.name]), scale=HZ)
            if not f.name.startswith("disk"):
                check_magnitude_axis(f.figure.axes[0])
