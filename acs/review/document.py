"""The machine-readable record of a review (``margins.json``): every margin, requirement and
pass/fail, with the acs version and the hashes of the input files (supplied by the caller:
this module reads no file)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from acs.analysis.results import to_builtin
from acs.review.baseline import Comparison, review_values
from acs.review.review import DesignReview

SCHEMA = "acs.review/1"


def _flight(f) -> dict[str, Any]:  # noqa: ANN001
    if f.result is None:
        return {"scenario": f.scenario, "passed": False, "failure": f.failure}
    s = f.result.summary()
    s["wall_s"] = f.wall_s
    return s


def review_document(
    review: DesignReview,
    *,
    version: str,
    inputs: Mapping[str, str],
    comparison: Comparison | None = None,
) -> dict[str, Any]:
    """JSON-ready dict (strict JSON: ``inf`` as the string ``"inf"``) of ``review``.

    ``inputs`` maps each input file (design, model, scenarios, modal data) to its SHA-256.
    """
    spec = review.spec
    d = review.design
    sweep = None
    if review.sweep is not None:
        sweep = {
            "hinges": list(review.sweep_hinges),
            "points": to_builtin(review.sweep.points),
            "worst": to_builtin(review.sweep.worst),
        }
    doc: dict[str, Any] = {
        "schema": SCHEMA,
        "acs_version": version,
        "design": spec.name,
        "description": spec.description,
        "family": spec.family.value,
        "inputs": dict(inputs),
        "passed": review.passed,
        "requirements": to_builtin(review.requirements),
        "checks": to_builtin(review.checks),
        "margins": to_builtin(review_values(review).values),
        "sampling": {"rate_hz": 1.0 / d.dt, "delay_s": spec.sampling.delay},
        "truncation": to_builtin([r.to_dict() for r in d.truncation]),
        "analysis": review.analysis.to_dict(),
        "flexible": {str(k): to_builtin(v) for k, v in review.flexible.items()},
        "full_model": None if review.full is None else review.full.to_dict(),
        "hinge_sweep": sweep,
        "dispersion_sweep": None
        if review.dispersion is None
        else {
            "parameters": list(review.dispersion.parameters),
            "points": to_builtin(review.dispersion.points),
            "worst": to_builtin(review.dispersion.worst),
        },
        "flights": [_flight(f) for f in review.flights],
        "warnings": list(d.warnings),
        "timings_s": dict(review.timings),
    }
    if comparison is not None:
        doc["baseline"] = to_builtin(comparison)
    return doc


__all__ = ["SCHEMA", "review_document"]
