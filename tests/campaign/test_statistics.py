"""Campaign statistics against scipy and closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from acs.campaign.statistics import (
    clopper_pearson,
    ranks,
    samples_needed,
    sensitivity,
    spearman,
    summarise,
    upper_bound,
)


@pytest.mark.parametrize("n", [1, 7, 200, 1108, 5000])
@pytest.mark.parametrize("confidence", [0.9, 0.95, 0.9973])
def test_clopper_pearson_matches_scipy_binomtest(n, confidence):
    # independent oracle: scipy's exact interval (its own beta-quantile route); both are
    # beta quantiles evaluated in double precision, so 1e-12 absolute is the bar
    for k in sorted({0, 1, n // 3, n // 2, n - 1, n}):
        ref = stats.binomtest(k, n).proportion_ci(confidence_level=confidence, method="exact")
        lo, hi = clopper_pearson(k, n, confidence)
        assert lo == pytest.approx(ref.low, abs=1e-12)
        assert hi == pytest.approx(ref.high, abs=1e-12)


def test_upper_bound_is_the_one_sided_binomial_limit():
    # the bound p_u solves P(X <= k; n, p_u) = 1 - C (oracle: the binomial cdf itself)
    for k, n in [(0, 200), (3, 200), (10, 1000)]:
        p = upper_bound(k, n, 0.95)
        assert stats.binom.cdf(k, n, p) == pytest.approx(0.05, abs=1e-12)
    # zero failures: closed form 1 - (1 - C)^(1/n)
    assert upper_bound(0, 200, 0.95) == pytest.approx(1 - 0.05 ** (1 / 200), rel=1e-12)


@pytest.mark.parametrize(("p", "c"), [(0.9973, 0.95), (0.99, 0.9), (0.95, 0.99), (0.999, 0.5)])
def test_zero_failure_sample_size_closed_form(p, c):
    n = samples_needed(p, c)
    assert n == math.ceil(math.log(1 - c) / math.log(p))
    # and it is the smallest: n passes, n - 1 does not (p^n is P(0 failures))
    assert p**n <= 1 - c < p ** (n - 1)


def test_ecss_three_sigma_at_95_percent():
    # 99.73 % at 95 %: ln(0.05)/ln(0.9973) = 1108.03 -> 1109 (0.9973^1108 = 0.050004 > 0.05)
    assert samples_needed(0.9973, 0.95) == 1109


@pytest.mark.parametrize("failures", [1, 2, 5])
def test_sample_size_with_failures_brute_force(failures):
    p, c = 0.99, 0.95
    n = samples_needed(p, c, failures)
    # brute force: the first n with P(X <= f) <= 1 - C
    first = next(
        m for m in range(failures + 1, 10_000) if stats.binom.cdf(failures, m, 0.01) <= 0.05
    )
    assert n == first


def test_summary_against_numpy():
    rng = np.random.default_rng(1)
    x = rng.normal(size=101)
    x[[3, 7]] = [np.inf, np.nan]
    s = summarise(x, (5, 50, 95))
    good = x[np.isfinite(x)]
    assert (s.n, s.n_bad) == (99, 2)
    assert s.min == good.min() and s.max == good.max()
    assert s.mean == pytest.approx(good.mean(), rel=1e-15)
    assert s.std == pytest.approx(np.std(good, ddof=1), rel=1e-15)
    assert s.percentiles[50.0] == np.median(good)


def test_spearman_matches_scipy_with_ties():
    rng = np.random.default_rng(2)
    x = rng.integers(0, 10, 300).astype(float)  # many ties
    y = x**2 + rng.normal(size=300) * 5
    assert spearman(x, y) == pytest.approx(stats.spearmanr(x, y).statistic, abs=1e-13)
    assert np.array_equal(ranks(np.array([3.0, 1.0, 3.0, 2.0])), [3.5, 1.0, 3.5, 2.0])


def test_sensitivity_ranks_the_driving_parameter_first():
    rng = np.random.default_rng(3)
    X = rng.uniform(size=(400, 3))
    y = -5 * X[:, 2] + 0.5 * X[:, 0] + 0.1 * rng.normal(size=400)
    order = [n for n, _ in sensitivity(["a", "b", "c"], X, y)]
    assert order[0] == "c" and order[-1] == "b"
