"""Campaign statistics: summaries, failure probabilities with Clopper-Pearson intervals,
the sample count a probability claim needs, and rank-correlation sensitivities.

References
----------
C. J. Clopper, E. S. Pearson, "The use of confidence or fiducial limits illustrated in the
case of the binomial", Biometrika 26 (1934) 404-413.
ECSS-E-HB-60-10A, Control performance guidelines (2010), statistical interpretation of
pointing budgets.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import special, stats

from acs.errors import AcsInputError


@dataclass(frozen=True, kw_only=True)
class Summary:
    """Sample statistics of one quantity over its finite values (``n`` of them; ``n_bad``
    non-finite values, e.g. margins of an unstable sample, are counted apart)."""

    n: int
    n_bad: int
    min: float
    max: float
    mean: float
    std: float
    percentiles: dict[float, float]


def summarise(
    x: Sequence[float] | np.ndarray, percentiles: Sequence[float] = (5.0, 50.0, 95.0)
) -> Summary:
    """:class:`Summary` of ``x``; ``std`` is the sample standard deviation (``ddof=1``; 0 for
    one value); percentiles by linear interpolation (numpy's default)."""
    a = np.asarray(x, float)
    good = a[np.isfinite(a)]
    if good.size == 0:
        nan = math.nan
        return Summary(
            n=0, n_bad=a.size, min=nan, max=nan, mean=nan, std=nan,
            percentiles={float(p): nan for p in percentiles},
        )  # fmt: skip
    return Summary(
        n=int(good.size),
        n_bad=int(a.size - good.size),
        min=float(good.min()),
        max=float(good.max()),
        mean=float(good.mean()),
        std=float(good.std(ddof=1)) if good.size > 1 else 0.0,
        percentiles={float(p): float(np.percentile(good, p)) for p in percentiles},
    )


def clopper_pearson(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Exact two-sided ``confidence`` interval of a binomial proportion from ``k``
    successes in ``n`` trials: ``[B(a/2; k, n-k+1), B(1-a/2; k+1, n-k)]`` with ``B`` the
    beta quantile and ``a = 1 - confidence`` (0 and 1 at the ends ``k = 0``, ``k = n``)."""
    if not (0 <= k <= n and n >= 1):
        raise AcsInputError(f"need 0 <= k <= n, n >= 1; got k={k}, n={n}")
    if not 0.0 < confidence < 1.0:
        raise AcsInputError(f"confidence must be in (0, 1), got {confidence}")
    a = 1.0 - confidence
    lo = 0.0 if k == 0 else float(special.betaincinv(k, n - k + 1, a / 2))
    hi = 1.0 if k == n else float(special.betaincinv(k + 1, n - k, 1 - a / 2))
    return lo, hi


def upper_bound(k: int, n: int, confidence: float = 0.95) -> float:
    """One-sided exact upper ``confidence`` bound of a failure probability (``k`` failures
    in ``n``): the largest ``p`` with ``P(X <= k; n, p) >= 1 - confidence``."""
    if k >= n:
        return 1.0
    return float(special.betaincinv(k + 1, n - k, confidence))


def samples_needed(probability: float, confidence: float, failures: int = 0) -> int:
    """Smallest ``n`` such that ``failures`` or fewer failures in ``n`` samples show the
    success probability is at least ``probability`` at ``confidence``: ``P(X <= failures;
    n, 1 - probability) <= 1 - confidence``. For zero failures the closed form ``n =
    ceil(ln(1 - C) / ln(p))``."""
    p, c = float(probability), float(confidence)
    if not (0.0 < p < 1.0 and 0.0 < c < 1.0):
        raise AcsInputError(f"probability and confidence must be in (0, 1), got {p}, {c}")
    q = 1.0 - p
    if failures == 0:
        n = math.ceil(math.log1p(-c) / math.log(p))
        # ceil of a rounded quotient: settle an exact integer either way
        while n > 1 and p ** (n - 1) <= 1.0 - c:
            n -= 1
        while p**n > 1.0 - c:
            n += 1
        return n
    n = failures + 1
    hi = n
    while stats.binom.cdf(failures, hi, q) > 1.0 - c:
        hi *= 2
    lo = hi // 2 if hi > n else n
    while lo < hi:  # the cdf falls as n grows: bisect the first n that passes
        mid = (lo + hi) // 2
        if stats.binom.cdf(failures, mid, q) <= 1.0 - c:
            hi = mid
        else:
            lo = mid + 1
    return lo


def ranks(x: np.ndarray) -> np.ndarray:
    """Average ranks (ties share the mean of their positions), 1-based."""
    x = np.asarray(x, float)
    order = np.argsort(x, kind="mergesort")
    r = np.empty(x.size)
    xs = x[order]
    i = 0
    while i < x.size:
        j = i
        while j + 1 < x.size and xs[j + 1] == xs[i]:
            j += 1
        r[order[i : j + 1]] = 0.5 * (i + j) + 1.0
        i = j + 1
    return r


def spearman(x: Sequence[float] | np.ndarray, y: Sequence[float] | np.ndarray) -> float:
    """Spearman rank correlation: Pearson correlation of the average ranks, over the pairs
    where both are finite (NaN with fewer than 3 pairs or a constant column)."""
    a, b = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(a) & np.isfinite(b)
    if ok.sum() < 3:
        return math.nan
    ra, rb = ranks(a[ok]), ranks(b[ok])
    ra -= ra.mean()
    rb -= rb.mean()
    den = math.sqrt(float(ra @ ra) * float(rb @ rb))
    return math.nan if den == 0.0 else float(ra @ rb) / den


def sensitivity(
    names: Sequence[str], X: np.ndarray, y: Sequence[float] | np.ndarray
) -> list[tuple[str, float]]:
    """Parameters ranked by ``|spearman(X[:, j], y)|``, largest first (NaN last)."""
    rho = [(n, spearman(X[:, j], y)) for j, n in enumerate(names)]
    return sorted(rho, key=lambda t: (math.isnan(t[1]), -abs(t[1]) if not math.isnan(t[1]) else 0))


__all__ = [
    "Summary",
    "clopper_pearson",
    "ranks",
    "samples_needed",
    "sensitivity",
    "spearman",
    "summarise",
    "upper_bound",
]
