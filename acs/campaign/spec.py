"""What a robustness campaign is: frozen data read from a campaign file
(:mod:`acs.io.campaign_file`, format in ``docs/campaigns.md``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from acs.campaign.distributions import Distribution, Sampler, to_values, unit_design
from acs.errors import AcsInputError


@dataclass(frozen=True, kw_only=True)
class Parameter:
    """One uncertain parameter: its name (:mod:`acs.campaign.perturb`) and distribution."""

    name: str
    distribution: Distribution


@dataclass(frozen=True, kw_only=True)
class Statistics:
    """How the campaign is judged.

    Attributes
    ----------
    max_failure_probability : a requirement fails the campaign when the upper
        Clopper-Pearson bound of its failure probability (at ``confidence``) exceeds this
        (None: no verdict, exit 0).
    confidence : two-sided confidence of the intervals and of the upper bound (0..1).
    probability : success probability the sample-size rule is asked for (0.9973: 3 sigma).
    percentiles : reported percentiles (0..100).
    """

    max_failure_probability: float | None = None
    confidence: float = 0.95
    probability: float = 0.9973
    percentiles: tuple[float, ...] = (1.0, 5.0, 50.0, 95.0, 99.0)


@dataclass(frozen=True, kw_only=True)
class WorstCaseSettings:
    """The worst-case search (:mod:`acs.campaign.worst`): which requirement values, how many
    of the worst samples start a local search besides the box corners, the budget of each
    local search, and of the global phase (differential evolution: ``global_evaluations``
    evaluations of ``population`` members, 0: automatic; ``global_evaluations = 0``: none)."""

    requirements: tuple[str, ...] = ()
    starts: int = 3
    corners: bool = True
    max_evaluations: int = 60
    global_evaluations: int = 1000
    population: int = 0


@dataclass(frozen=True, kw_only=True)
class CampaignSpec:
    """A campaign: the design, the uncertain parameters, how many samples of which sampler,
    what to evaluate, the seed.

    Attributes
    ----------
    name : campaign name.
    path : the campaign file (for messages; its directory anchors relative paths).
    design_path : the design file.
    parameters : the uncertain parameters, in file order (the columns of the design).
    sampler, samples, seed : the unit design (:func:`acs.campaign.distributions.unit_design`).
    requirements : ids of the design's loop requirements evaluated per sample (empty: all).
    analysis : ``"fast"`` (only what the requirements read, relinearised without casadi:
        :mod:`acs.campaign.margins`, :mod:`acs.campaign.relin`) or ``"full"`` (the general
        linearisation and loop analysis of ``acs check``).
    flights : also fly the design's scenarios of its scenario requirements per sample on
        the nonlinear model (:mod:`acs.campaign.flights`).
    statistics : :class:`Statistics`.
    worst_case : :class:`WorstCaseSettings` or None.
    """

    name: str
    path: Path
    design_path: Path
    parameters: tuple[Parameter, ...]
    sampler: Sampler = Sampler.MONTE_CARLO
    samples: int = 100
    seed: int = 0
    requirements: tuple[str, ...] = ()
    analysis: str = "fast"
    flights: bool = False
    statistics: Statistics = field(default_factory=Statistics)
    worst_case: WorstCaseSettings | None = None
    description: str = ""

    def __post_init__(self) -> None:
        if self.samples < 1:
            raise AcsInputError(f"samples must be >= 1, got {self.samples}", where=str(self.path))

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters)

    @property
    def count(self) -> int:
        """Number of samples (``2^d`` for corners)."""
        if self.sampler is Sampler.CORNERS:
            return 2 ** len(self.parameters)
        return self.samples

    def values(self, indices: range | None = None) -> np.ndarray:
        """``(n, d)`` parameter values of the samples ``indices`` (default all)."""
        u = unit_design(
            self.sampler, self.count, len(self.parameters), seed=self.seed, indices=indices
        )
        return to_values(
            tuple(p.distribution for p in self.parameters),
            u,
            corners=self.sampler is Sampler.CORNERS,
        )

    def bounds(self) -> np.ndarray:
        """``(d, 2)`` box of the parameters (:meth:`Distribution.bounds`)."""
        return np.array([p.distribution.bounds() for p in self.parameters], float)


__all__ = ["CampaignSpec", "Parameter", "Statistics", "WorstCaseSettings"]
