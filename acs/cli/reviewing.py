"""Shared by ``acs report``, ``acs check`` and the pytest plugin: read a design file and its
inputs, review it, compare it against its baseline, and turn the outcome into check items
(one per requirement, per built-in stability check, and the baseline) with one message each.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

from acs import __version__
from acs.design.spec import DesignSpec
from acs.errors import AcsInputError
from acs.review.baseline import BaselineValues, Comparison, Tolerance, compare, review_values
from acs.review.review import DesignReview, ReviewSettings, review_design


@dataclass(frozen=True)
class CheckItem:
    """One pass/fail item of a design (a requirement, a stability check, the baseline)."""

    name: str
    passed: bool
    message: str
    skipped: bool = False


@dataclass(frozen=True)
class DesignCheck:
    spec: DesignSpec
    review: DesignReview
    comparison: Comparison | None
    baseline: Path
    items: tuple[CheckItem, ...]
    inputs: dict[str, str]


def load_spec(path: Path, *, need_requirements: bool) -> DesignSpec:
    """Load a design file for ``acs report``/``acs check``/the pytest plugin. The file is
    validated by :func:`acs.io.design_file.load_design` (the one validator, also used by
    ``acs design`` and ``acs verify``); ``need_requirements`` only adds what these commands
    need besides a valid file: at least one requirement to evaluate."""
    from acs.io.design_file import load_design

    spec = load_design(Path(path))
    if need_requirements and not spec.requirements:
        raise AcsInputError(
            "the design has no [[requirement]] tables: nothing to check", where=str(path)
        )
    return spec


#: What ``acs check`` computes: no sweeps, no step comparison (report-only sections).
CHECK_SETTINGS = ReviewSettings(hinge_sweep=False, dispersion_sweep=(), step_deg=0.0)


def review_spec(
    spec: DesignSpec,
    *,
    fly: bool = True,
    progress: Callable[[str, float], None] | None = None,
    settings: ReviewSettings | None = None,
) -> tuple[DesignReview, dict[str, str]]:
    """Load the design's model and scenarios; review it; hash its inputs."""
    from acs.io.model_file import load_model
    from acs.io.review_file import input_hashes
    from acs.io.scenario_file import load_scenario

    sc = load_model(spec.model_path)
    scenarios = [load_scenario(p, orbit=sc.orbit) for p in spec.scenario_paths] if fly else []
    settings = replace(settings or ReviewSettings(), fly=fly)
    review = review_design(spec, sc, scenarios, settings=settings, progress=progress)
    return review, input_hashes(spec)


def tolerances(spec: DesignSpec) -> dict[str, Tolerance]:
    return {q: Tolerance(abs=a, rel=r) for q, (a, r) in spec.check.tolerances.items()}


def compare_baseline(
    spec: DesignSpec, review: DesignReview, baseline: Path, old: BaselineValues | None = None
) -> Comparison | None:
    """Compare against ``baseline`` (``old``: already read) if the file exists."""
    from acs.io.review_file import read_baseline

    if old is None:
        if not baseline.exists():
            return None
        old = read_baseline(baseline, design=spec.name)
    new = review_values(review)
    return compare(
        spec.name,
        old.values,
        new.values,
        senses={**old.senses, **new.senses},
        quantities={**old.quantities, **new.quantities},
        tolerances=tolerances(spec),
        unstable=not review.analysis.stability.stable,
    )


def items_of(
    review: DesignReview, comparison: Comparison | None, baseline: Path
) -> tuple[CheckItem, ...]:
    items = [CheckItem(r.id, r.passed, r.message) for r in review.requirements]
    evaluated = {r.id for r in review.requirements}
    for r in review.spec.requirements:
        if r.id not in evaluated:
            items.append(
                CheckItem(r.id, True, f"{r.id}: skipped (scenario {r.scenario!r} not flown)", True)
            )
    items += [CheckItem(c.id, c.passed, c.message) for c in review.checks]
    if comparison is None:
        items.append(
            CheckItem(
                "baseline",
                True,
                f"no baseline {baseline} (acs check --update-baseline creates it)",
                skipped=True,
            )
        )
    else:
        reg = comparison.regressions
        msg = (
            f"baseline {baseline}: {comparison.compared} quantities within tolerance"
            if not reg
            else f"baseline {baseline}: {len(reg)} of {comparison.compared} quantities "
            "regressed beyond tolerance:\n" + "\n".join(f"      {c.message}" for c in reg)
        )
        items.append(CheckItem("baseline", not reg, msg))
    return tuple(items)


def check_spec(
    spec: DesignSpec,
    *,
    baseline: Path | None = None,
    fly: bool = True,
    progress: Callable[[str, float], None] | None = None,
) -> DesignCheck:
    """Review a design (loaded with :func:`load_spec`) and compare it against its baseline."""
    from acs.io.review_file import baseline_path, read_baseline

    bpath = Path(baseline) if baseline is not None else baseline_path(spec)
    if baseline is not None and not bpath.exists():
        raise AcsInputError("baseline file not found", where=str(bpath))
    # a bad baseline is bad input: refused before the computation
    old = read_baseline(bpath, design=spec.name) if bpath.exists() else None
    review, inputs = review_spec(spec, fly=fly, progress=progress, settings=CHECK_SETTINGS)
    comparison = compare_baseline(spec, review, bpath, old)
    return DesignCheck(
        spec=spec,
        review=review,
        comparison=comparison,
        baseline=bpath,
        items=items_of(review, comparison, bpath),
        inputs=inputs,
    )


def update_baseline(check: DesignCheck) -> Path:
    """Write the baseline of ``check`` (the only writer of baseline files)."""
    from acs.io.review_file import file_sha256, write_baseline

    spec = check.spec
    return write_baseline(
        check.baseline,
        review_values(check.review),
        design=spec.name,
        version=__version__,
        design_sha256=file_sha256(Path(spec.source)) if spec.source else "",
    )


__all__ = [
    "CheckItem",
    "DesignCheck",
    "check_spec",
    "compare_baseline",
    "items_of",
    "load_spec",
    "review_spec",
    "update_baseline",
]
