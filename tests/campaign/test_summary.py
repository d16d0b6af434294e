"""Campaign summary on hand-made rows; campaign-file parsing of every sampler/distribution."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from acs.campaign.distributions import Choice, LogUniform, Normal, Sampler, Uniform
from acs.campaign.spec import Statistics
from acs.campaign.summary import campaign_summary
from acs.io.campaign_file import parse_campaign

ROOT = Path(__file__).resolve().parents[2]


def _rows(n: int, fail: set[int], error: set[int]):
    rows = []
    for k in range(n):
        x = k / n
        if k in error:
            rows.append({"sample": k, "parameters": {"a": x, "b": 1 - x}, "values": {},
                         "status": "error", "error": "boom", "wall_s": 0.0})  # fmt: skip
            continue
        v = 10.0 - 5.0 * x
        rows.append({"sample": k, "parameters": {"a": x, "b": (k * 7919) % n / n},
                     "values": {"gm": v, "gm.passed": k not in fail},
                     "status": "ok", "error": "", "wall_s": 0.0})  # fmt: skip
    return rows


def test_summary_counts_failures_and_errors():
    rows = _rows(200, fail={3, 50, 70}, error={10})
    st = Statistics(max_failure_probability=0.05, confidence=0.95, percentiles=(50.0,))
    s = campaign_summary("t", [("gm", "min", 6.0)], rows, ("a", "b"), st)
    (q,) = s["requirements"]
    assert (q["failures"], q["errors"]) == (4, 1)  # an erroring sample counts as failing
    assert q["failure_probability"] == 4 / 200
    ref = stats.binomtest(4, 200).proportion_ci(0.95, method="exact")
    assert q["interval"] == pytest.approx([ref.low, ref.high], abs=1e-12)
    # verdict on the one-sided upper bound: P(X <= 4; 200, ub) = 0.05
    assert stats.binom.cdf(4, 200, q["upper_bound"]) == pytest.approx(0.05, abs=1e-12)
    assert q["passed"] is (q["upper_bound"] <= 0.05)
    good = np.array([r["values"]["gm"] for r in rows if r["status"] == "ok"])
    assert q["summary"]["min"] == good.min() and q["summary"]["n"] == 199
    assert q["summary"]["percentiles"]["50"] == np.median(good)
    # gm falls with a exactly (rank correlation -1), b is a scramble
    assert q["sensitivity"][0][0] == "a" and q["sensitivity"][0][1] == pytest.approx(-1.0)
    # the worst samples: the erroring one (no value: worst possible), then the smallest
    # margins (the last indices; 199 is the minimum)
    assert q["worst_samples"][:3] == [10, 199, 198]
    assert s["claim"]["samples_needed_zero_failures"] == 1109  # ceil(1108.03)


def _doc(**over):
    doc = {
        "schema_version": 1,
        "design": "../seed_pd_notch.toml",
        "parameter": [
            {"name": "a", "distribution": "uniform", "low": 0.0, "high": 1.0},
            {"name": "b", "distribution": "normal", "mean": 1.0, "std": 0.1, "low": 0.8},
            {"name": "c", "distribution": "log_uniform", "low": 0.5, "high": 2.0},
            {"name": "d", "distribution": "choice", "values": [1.0, 2.0]},
        ],
    }
    doc.update(over)
    return doc


def test_parse_every_distribution_and_sampler():
    path = ROOT / "designs" / "campaigns" / "x.toml"
    c = parse_campaign(_doc(), path=path)
    d = [p.distribution for p in c.parameters]
    assert d == [
        Uniform(low=0.0, high=1.0),
        Normal(mean=1.0, std=0.1, low=0.8, high=None),
        LogUniform(low=0.5, high=2.0),
        Choice(values=(1.0, 2.0)),
    ]
    assert c.sampler is Sampler.MONTE_CARLO and c.count == 100
    for s in ("latin_hypercube", "sobol"):
        v = parse_campaign(_doc(sampler=s, samples=50), path=path).values()
        assert v.shape == (50, 4) and np.all(v[:, 1] >= 0.8)
    corners = parse_campaign(_doc(sampler="corners"), path=path)
    assert corners.count == 16
    box = corners.values()
    assert set(box[:, 1]) == {0.8, 1.0 + 3 * 0.1} and set(box[:, 3]) == {1.0, 2.0}
    assert math.isclose(float(np.min(box[:, 2])), 0.5)
