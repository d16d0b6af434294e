"""Margins and requirement values against a stored baseline, with per-quantity tolerances.

A baseline holds, for one design, the flat margins of :meth:`DesignReview.margins` (every one
"larger is better") and the value of every requirement (``req.<id>``, better in the
requirement's sense). A quantity **regresses** when it got worse by more than its tolerance:

* margins: ``new < old - tol``; requirement values: ``new < old - tol`` (``min``) or
  ``new > old + tol`` (``max``);
* ``tol = max(abs, rel * |old|)`` from the quantity's :class:`Tolerance`, looked up by the
  last part of the key (``phase_margin_deg``...) or, for requirements, the quantity name;
* margins are capped before comparing (:data:`CAPS`): a gain margin of 80 dB and of ``inf``
  both count as 60 dB, so that an irrelevant change far beyond any requirement (a phase
  crossing appearing at -75 dB) is not a regression;
* a quantity in the baseline but missing now (a mode renamed, a loop gone) and a new one
  are listed, not regressions; an unstable loop (no margins at all) regresses everything.

Improvements beyond tolerance are listed too, so a reviewer sees why to update the baseline.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

from acs.analysis.results import Result
from acs.errors import AcsInputError
from acs.review.requirements import format_value

if TYPE_CHECKING:  # the design-file reader imports the tolerance names: keep this light
    from acs.review.review import DesignReview


@dataclass(frozen=True, kw_only=True)
class Tolerance(Result):
    """Allowed worsening: ``max(abs, rel * |old|)``."""

    abs: float = 0.0
    rel: float = 0.0

    def __post_init__(self) -> None:
        for name in ("abs", "rel"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise AcsInputError(f"tolerance {name} must be a finite number >= 0, got {v!r}")

    def of(self, old: float) -> float:
        return max(self.abs, self.rel * abs(old)) if math.isfinite(old) else self.abs


#: Default tolerances by quantity (last part of the key). Gain margins move by tenths of a
#: dB when a gain changes by a few per cent; a 0.5 dB / 1 deg change is what a reviewer
#: would notice. Time-domain metrics (deterministic: seeded noise) by a relative amount.
DEFAULT_TOLERANCES: dict[str, Tolerance] = {
    "gain_margin_db": Tolerance(abs=0.5),
    "gain_reduction_margin_db": Tolerance(abs=0.5),
    "disk_gain_margin_db": Tolerance(abs=0.5),
    "phase_margin_deg": Tolerance(abs=1.0),
    "delay_margin_s": Tolerance(rel=0.05),
    "modulus_margin": Tolerance(abs=0.02),
    "disk_margin": Tolerance(abs=0.02),
    "attenuation_db": Tolerance(abs=1.0),
    "flexible_attenuation_db": Tolerance(abs=1.0),
    "settling_time_s": Tolerance(abs=1.0, rel=0.05),
    "tracking_settling_time_s": Tolerance(abs=1.0, rel=0.05),
    "rise_time_s": Tolerance(abs=1.0, rel=0.05),
    "peak_time_s": Tolerance(abs=1.0, rel=0.05),
    "overshoot_percent": Tolerance(abs=0.5),
    "pointing_error_deg": Tolerance(rel=0.05),
    "torque_peak_Nm": Tolerance(rel=0.05),
    "torque_rms_Nm": Tolerance(rel=0.05),
    "momentum_peak_Nms": Tolerance(rel=0.05),
    "saturation_time_s": Tolerance(abs=0.5),
}
FALLBACK = Tolerance(rel=0.05)

#: Caps applied before comparing (see the module docstring).
CAPS = {
    "gain_margin_db": 60.0,
    "gain_reduction_margin_db": 60.0,
    "disk_gain_margin_db": 60.0,
    "attenuation_db": 60.0,
    "flexible_attenuation_db": 60.0,
    "delay_margin_s": 100.0,
    "settling_time_s": 1e6,
    "tracking_settling_time_s": 1e6,
    "rise_time_s": 1e6,
}


def quantity_of(key: str) -> str:
    return key.rsplit(".", 1)[-1]


@dataclass(frozen=True, kw_only=True)
class Change(Result):
    """One quantity that moved beyond its tolerance (or appeared/disappeared)."""

    key: str
    old: float | None
    new: float | None
    tolerance: float
    kind: str  #: "regressed", "improved", "missing", "new"
    message: str


@dataclass(frozen=True, kw_only=True)
class Comparison(Result):
    """The outcome of comparing a review against its baseline."""

    design: str
    changes: tuple[Change, ...]
    compared: int

    @property
    def regressions(self) -> tuple[Change, ...]:
        return tuple(c for c in self.changes if c.kind == "regressed")

    @property
    def passed(self) -> bool:
        return not self.regressions


def _fmt6(v: float | None) -> str:
    return format_value(v, digits=6)


def _cap(q: str, v: float) -> float:
    c = CAPS.get(q)
    return v if c is None or math.isnan(v) else min(v, c)


def compare(
    design: str,
    old: Mapping[str, float],
    new: Mapping[str, float],
    *,
    senses: Mapping[str, str] | None = None,
    quantities: Mapping[str, str] | None = None,
    tolerances: Mapping[str, Tolerance] | None = None,
    unstable: bool = False,
) -> Comparison:
    """Compare the flat values ``new`` of ``design`` against the baseline values ``old``.

    A key regresses when it got worse by more than its tolerance
    ``max(abs, rel * |old|)`` (after the :data:`CAPS`), improves when it got better by more;
    keys only in ``old`` are missing (regressed when ``unstable``), keys only in ``new``
    are new. The changes are sorted regressed, missing, improved, new (the rules are in
    the module docstring).

    ``senses`` maps a key to ``"min"`` (larger is better, the default) or ``"max"``,
    ``quantities`` a key to its tolerance name (default: the key's last part);
    ``tolerances`` overrides :data:`DEFAULT_TOLERANCES` by quantity name; ``unstable``: the
    new closed loop is unstable, so every missing quantity counts as regressed.
    """
    tol_of = {**DEFAULT_TOLERANCES, **dict(tolerances or {})}
    senses = senses or {}
    quantities = quantities or {}
    changes = []
    compared = 0
    for key, o in old.items():
        q = quantities.get(key, quantity_of(key))
        tol = tol_of.get(q, FALLBACK)
        if key not in new:
            why = "closed loop unstable, no margins" if unstable else "not computed now"
            changes.append(
                Change(
                    key=key,
                    old=o,
                    new=None,
                    tolerance=tol.of(o),
                    kind="regressed" if unstable else "missing",
                    message=f"{design}: {key} was {_fmt6(o)}, {why}",
                )
            )
            continue
        n = new[key]
        compared += 1
        sign = -1.0 if senses.get(key, "min") == "max" else 1.0
        oc, nc = _cap(q, o), _cap(q, n)
        t = tol.of(oc)
        if math.isnan(nc) and not math.isnan(oc):
            worse, better = True, False
        elif math.isinf(oc) and math.isinf(nc) and oc == nc:
            worse = better = False
        else:
            d = sign * (nc - oc)  # > 0: better
            worse, better = d < -t, d > t
        if worse or better:
            kind = "regressed" if worse else "improved"
            changes.append(
                Change(
                    key=key,
                    old=o,
                    new=n,
                    tolerance=t,
                    kind=kind,
                    message=f"{design}: {key} {kind}: {_fmt6(o)} -> {_fmt6(n)} (tolerance {t:.3g})",
                )
            )
    for key, n in new.items():
        if key not in old:
            changes.append(
                Change(
                    key=key,
                    old=None,
                    new=n,
                    tolerance=0.0,
                    kind="new",
                    message=f"{design}: {key} = {_fmt6(n)} is not in the baseline",
                )
            )
    order = {"regressed": 0, "missing": 1, "improved": 2, "new": 3}
    changes.sort(key=lambda c: (order[c.kind], c.key))
    return Comparison(design=design, changes=tuple(changes), compared=compared)


@dataclass(frozen=True, kw_only=True)
class BaselineValues:
    """What a baseline stores: ``values[key]``, its ``senses[key]`` (``min``: larger is
    better) and ``quantities[key]`` (the tolerance name)."""

    values: dict[str, float]
    senses: dict[str, str]
    quantities: dict[str, str]


def review_values(review: DesignReview) -> BaselineValues:
    """The design-plant margins and ``req.<id>`` for every evaluated requirement."""
    values = dict(review.margins())
    senses = {k: "min" for k in values}
    quantities = {k: quantity_of(k) for k in values}
    for r in review.requirements:
        if r.value is not None:
            key = f"req.{r.id}"
            values[key], senses[key], quantities[key] = float(r.value), r.sense, r.quantity
    return BaselineValues(values=values, senses=senses, quantities=quantities)


__all__ = [
    "BaselineValues",
    "CAPS",
    "DEFAULT_TOLERANCES",
    "Change",
    "Comparison",
    "Tolerance",
    "compare",
    "quantity_of",
    "review_values",
]
