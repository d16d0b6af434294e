"""The statistics of a finished campaign, per requirement, and its verdict."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from acs.campaign.spec import Statistics
from acs.campaign.statistics import (
    clopper_pearson,
    samples_needed,
    sensitivity,
    summarise,
    upper_bound,
)


@dataclass(frozen=True, kw_only=True)
class QuantityStats:
    """One requirement over the campaign. A sample fails it when its verdict is false or
    when the sample raised (``errors``, counted as failures: nothing shows it passed)."""

    id: str
    summary: dict[str, Any]
    n: int
    failures: int
    errors: int
    failure_probability: float
    interval: tuple[float, float]
    upper_bound: float
    passed: bool | None
    sensitivity: list[tuple[str, float]]
    worst: list[int]


def quantity_stats(
    rid: str,
    sense: str,
    rows: Sequence[dict[str, Any]],
    names: Sequence[str],
    st: Statistics,
) -> QuantityStats:
    """Statistics of requirement ``rid`` (``sense``: ``"min"``/``"max"``) over ``rows``."""
    n = len(rows)
    vals = np.array(
        [math.nan if r["values"].get(rid) is None else r["values"][rid] for r in rows], float
    )
    errors = sum(r["status"] != "ok" for r in rows)
    fails = sum(r["status"] != "ok" or r["values"].get(f"{rid}.passed") is False for r in rows)
    s = summarise(vals, st.percentiles)
    X = np.array([[r["parameters"][p] for p in names] for r in rows], float).reshape(n, len(names))
    worst_key = np.where(np.isfinite(vals), vals if sense == "min" else -vals, -math.inf)
    order = np.argsort(worst_key, kind="mergesort")[: min(5, n)]
    ub = upper_bound(fails, n, st.confidence)
    mfp = st.max_failure_probability
    return QuantityStats(
        id=rid,
        summary={
            "n": s.n,
            "non_finite": s.n_bad,
            "min": s.min,
            "max": s.max,
            "mean": s.mean,
            "std": s.std,
            "percentiles": {f"{k:g}": v for k, v in s.percentiles.items()},
        },  # fmt: skip
        n=n,
        failures=fails,
        errors=errors,
        failure_probability=fails / n,
        interval=clopper_pearson(fails, n, st.confidence),
        upper_bound=ub,
        passed=None if mfp is None else ub <= mfp,
        sensitivity=sensitivity(names, X, vals) if n >= 3 else [],
        worst=[int(rows[i]["sample"]) for i in order],
    )


def campaign_summary(
    name: str,
    requirements: Sequence[tuple[str, str, float]],
    rows: Sequence[dict[str, Any]],
    names: Sequence[str],
    st: Statistics,
) -> dict[str, Any]:
    """JSON-ready statistics: one entry per ``(id, sense, limit)`` requirement, the sample
    count the claim ``st.probability`` at ``st.confidence`` needs with no failure, and the
    verdict (``passed`` is None when the campaign sets no ``max_failure_probability``)."""
    qs = [quantity_stats(rid, sense, rows, names, st) for rid, sense, _ in requirements]
    verdicts = [q.passed for q in qs if q.passed is not None]

    def finite(x: float) -> float | None:
        return x if math.isfinite(x) else None

    return {
        "campaign": name,
        "samples": len(rows),
        "errors": sum(r["status"] != "ok" for r in rows),
        "confidence": st.confidence,
        "max_failure_probability": st.max_failure_probability,
        "claim": {
            "probability": st.probability,
            "confidence": st.confidence,
            "samples_needed_zero_failures": samples_needed(st.probability, st.confidence),
        },
        "passed": all(verdicts) if verdicts else None,
        "requirements": [
            {
                "id": q.id,
                "sense": sense,
                "limit": limit,
                "summary": {
                    k: (finite(v) if isinstance(v, float) else v)
                    for k, v in q.summary.items()
                    if k != "percentiles"
                }
                | {"percentiles": {k: finite(v) for k, v in q.summary["percentiles"].items()}},
                "failures": q.failures,
                "errors": q.errors,
                "failure_probability": q.failure_probability,
                "interval": list(q.interval),
                "upper_bound": q.upper_bound,
                "passed": q.passed,
                "sensitivity": [[p, finite(r)] for p, r in q.sensitivity],
                "worst_samples": q.worst,
            }
            for q, (_, sense, limit) in zip(qs, requirements, strict=True)
        ],
    }


__all__ = ["QuantityStats", "campaign_summary", "quantity_stats"]
