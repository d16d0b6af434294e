"""Modal truncation per appendage (docs/dynamics.md §5): by count, frequency cut-off, or cumulative
effective-mass fraction, with a report of what was kept and dropped.

Modes are ranked by frequency; a rule keeps the lowest ``k`` of them. Effective masses are
about the appendage interface (clamped modes): translational ``P_t[d,k]^2 / M_q[k,k]``
(kg) and rotational ``P_r[d,k]^2 / M_q[k,k]`` (kg m^2); fractions are relative to the
appendage mass and to the diagonal of its inertia about the interface, as Nastran's
MEFFMASS fractions. The complete set of cantilever modes of a lumped model sums to the
mass that is free to move (mass on clamped nodes never participates).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from acs.errors import AcsInputError
from acs.model.invariants import ModalInvariants
from acs.model.spec import FloatArray


class RuleKind(enum.Enum):
    COUNT = "modes"
    FREQUENCY = "freq_hz"
    MASS_FRACTION = "mass"


@dataclass(frozen=True, kw_only=True)
class TruncationRule:
    """Keep the lowest modes: ``COUNT`` (value = number), ``FREQUENCY`` (value = cut-off in
    Hz, inclusive) or ``MASS_FRACTION`` (value in (0, 1]: the fewest modes reaching that
    fraction in every direction with a non-zero total; all modes if unreachable)."""

    kind: RuleKind
    value: float

    def __post_init__(self) -> None:
        v = float(self.value)
        ok = {
            RuleKind.COUNT: v >= 0 and v == int(v),
            RuleKind.FREQUENCY: v > 0,
            RuleKind.MASS_FRACTION: 0 < v <= 1,
        }[self.kind]
        if not np.isfinite(v) or not ok:
            want = {
                RuleKind.COUNT: "an integer >= 0",
                RuleKind.FREQUENCY: "> 0 Hz",
                RuleKind.MASS_FRACTION: "in (0, 1]",
            }[self.kind]
            raise AcsInputError(f"truncation {self.kind.value} must be {want}, got {self.value}")

    @staticmethod
    def parse(text: str) -> TruncationRule:
        """``modes=6`` | ``freq_hz=20`` | ``mass=0.95``."""
        key, sep, val = text.partition("=")
        kinds = {k.value: k for k in RuleKind}
        if not sep or key.strip() not in kinds:
            raise AcsInputError(
                f"truncation rule must be one of modes=N, freq_hz=F, mass=X, got {text!r}"
            )
        try:
            num = float(val)
        except ValueError:
            raise AcsInputError(f"truncation rule {text!r}: {val!r} is not a number") from None
        return TruncationRule(kind=kinds[key.strip()], value=num)


@dataclass(frozen=True, kw_only=True)
class TruncationReport:
    """What a rule kept and dropped for one appendage (indices into its full mode list)."""

    appendage: str
    rule: TruncationRule | None
    kept: tuple[int, ...]
    dropped: tuple[int, ...]
    highest_kept_hz: float | None
    lowest_dropped_hz: float | None
    fraction_t: FloatArray  # (3,) kept effective mass / appendage mass
    fraction_r: FloatArray  # (3,) kept effective inertia / inertia about the interface
    residual_mass_t: FloatArray  # (3,) kg of effective mass in dropped modes
    residual_mass_r: FloatArray  # (3,) kg m^2
    note: str = ""

    def to_dict(self) -> dict[str, object]:
        return {
            "appendage": self.appendage,
            "rule": None if self.rule is None else f"{self.rule.kind.value}={self.rule.value:g}",
            "kept": [k + 1 for k in self.kept],
            "dropped": [k + 1 for k in self.dropped],
            "highest_kept_hz": self.highest_kept_hz,
            "lowest_dropped_hz": self.lowest_dropped_hz,
            "fraction_t": self.fraction_t.tolist(),
            "fraction_r": self.fraction_r.tolist(),
            "residual_mass_t_kg": self.residual_mass_t.tolist(),
            "residual_mass_r_kgm2": self.residual_mass_r.tolist(),
            "note": self.note,
        }


def select_modes(name: str, inv: ModalInvariants, rule: TruncationRule | None) -> TruncationReport:
    """Apply ``rule`` to one appendage's invariants (``None`` keeps every mode)."""
    order = np.argsort(inv.Omega, kind="stable")
    f_hz = inv.Omega / (2 * np.pi)
    m_t, m_r = inv.effective_mass()
    tot_t = np.full(3, inv.mass)
    tot_r = np.diag(inv.I0).copy()
    cum_t = np.cumsum(m_t[:, order], axis=1) / tot_t[:, None]
    cum_r = np.cumsum(m_r[:, order], axis=1) / tot_r[:, None]
    n = inv.n_modes
    note = ""
    if rule is None:
        k = n
    elif rule.kind is RuleKind.COUNT:
        k = min(int(rule.value), n)
        if int(rule.value) > n:
            note = f"asked for {int(rule.value)} modes, the data has {n}"
    elif rule.kind is RuleKind.FREQUENCY:
        k = int(np.sum(f_hz[order] <= rule.value))
    else:
        # Directions with a non-zero total participation over all available modes.
        active_t = cum_t[:, -1] > 1e-12 if n else np.zeros(3, bool)
        active_r = cum_r[:, -1] > 1e-12 if n else np.zeros(3, bool)
        k = n
        for j in range(n):
            if np.all(cum_t[active_t, j] >= rule.value) and np.all(
                cum_r[active_r, j] >= rule.value
            ):
                k = j + 1
                break
        else:
            if n:
                note = (
                    f"mass fraction {rule.value:g} not reached with all {n} modes "
                    f"(translational {np.round(cum_t[:, -1], 4).tolist()}, rotational "
                    f"{np.round(cum_r[:, -1], 4).tolist()}); kept all"
                )
    kept = np.sort(order[:k])
    dropped = np.sort(order[k:])
    frac_t = m_t[:, kept].sum(axis=1) / tot_t
    frac_r = m_r[:, kept].sum(axis=1) / tot_r
    return TruncationReport(
        appendage=name,
        rule=rule,
        kept=tuple(int(i) for i in kept),
        dropped=tuple(int(i) for i in dropped),
        highest_kept_hz=float(f_hz[kept].max()) if kept.size else None,
        lowest_dropped_hz=float(f_hz[dropped].min()) if dropped.size else None,
        fraction_t=frac_t,
        fraction_r=frac_r,
        residual_mass_t=m_t[:, dropped].sum(axis=1),
        residual_mass_r=m_r[:, dropped].sum(axis=1),
        note=note,
    )
