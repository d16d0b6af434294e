"""Distributions of uncertain parameters and the samplers that draw from them.

Every distribution maps a unit-uniform number ``u`` in ``(0, 1)`` to a value by its inverse
CDF (:meth:`Distribution.ppf`), so one sampler design serves all of them: Monte Carlo draws
``u`` from each sample's own generator (``numpy.random.SeedSequence(seed).spawn``: sample
``k`` is the same for any sample count and any worker), Latin hypercube and Sobol draw the
whole ``(n, d)`` design from :mod:`scipy.stats.qmc` seeded by the campaign seed, and the
corners of the box take every combination of the bounds (:meth:`Distribution.bounds`).
"""

from __future__ import annotations

import enum
import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy import special, stats

from acs.errors import AcsInputError

FloatArray = np.ndarray


@dataclass(frozen=True, kw_only=True)
class Uniform:
    """Uniform on ``[low, high]``."""

    low: float
    high: float

    def __post_init__(self) -> None:
        if not self.low <= self.high:
            raise AcsInputError(f"uniform: low must be <= high, got [{self.low}, {self.high}]")

    def ppf(self, u: FloatArray) -> FloatArray:
        return self.low + (self.high - self.low) * np.asarray(u, float)

    def bounds(self) -> tuple[float, float]:
        return float(self.low), float(self.high)


@dataclass(frozen=True, kw_only=True)
class Normal:
    """Normal ``N(mean, std^2)``, optionally truncated to ``[low, high]`` (``None``: open).

    The box of a worst-case search and the corners need finite bounds: an untruncated
    normal uses ``mean +- 3 std`` there."""

    mean: float
    std: float
    low: float | None = None
    high: float | None = None

    def __post_init__(self) -> None:
        if not self.std > 0.0:
            raise AcsInputError(f"normal: std must be > 0, got {self.std}")
        lo = -math.inf if self.low is None else self.low
        hi = math.inf if self.high is None else self.high
        if not lo < hi:
            raise AcsInputError(f"normal: low must be < high, got [{self.low}, {self.high}]")

    def _cdf_range(self) -> tuple[float, float]:
        a = 0.0 if self.low is None else special.ndtr((self.low - self.mean) / self.std)
        b = 1.0 if self.high is None else special.ndtr((self.high - self.mean) / self.std)
        return float(a), float(b)

    def ppf(self, u: FloatArray) -> FloatArray:
        a, b = self._cdf_range()
        x = self.mean + self.std * special.ndtri(a + (b - a) * np.asarray(u, float))
        lo = -math.inf if self.low is None else self.low
        hi = math.inf if self.high is None else self.high
        return np.clip(x, lo, hi)  # rounding at the truncation points only

    def bounds(self) -> tuple[float, float]:
        lo = self.mean - 3.0 * self.std if self.low is None else self.low
        hi = self.mean + 3.0 * self.std if self.high is None else self.high
        return float(lo), float(hi)


@dataclass(frozen=True, kw_only=True)
class LogUniform:
    """``log x`` uniform on ``[log low, log high]`` (``0 < low <= high``)."""

    low: float
    high: float

    def __post_init__(self) -> None:
        if not 0.0 < self.low <= self.high:
            raise AcsInputError(f"log_uniform: need 0 < low <= high, got [{self.low}, {self.high}]")

    def ppf(self, u: FloatArray) -> FloatArray:
        lo, hi = math.log(self.low), math.log(self.high)
        return np.exp(lo + (hi - lo) * np.asarray(u, float))

    def bounds(self) -> tuple[float, float]:
        return float(self.low), float(self.high)


@dataclass(frozen=True, kw_only=True)
class Choice:
    """One of ``values``, each with probability ``1 / len(values)``."""

    values: tuple[float, ...]

    def __post_init__(self) -> None:
        if not self.values:
            raise AcsInputError("choice: values must not be empty")

    def ppf(self, u: FloatArray) -> FloatArray:
        v = np.asarray(self.values, float)
        idx = np.minimum((np.asarray(u, float) * v.size).astype(int), v.size - 1)
        return v[idx]

    def bounds(self) -> tuple[float, float]:
        return float(min(self.values)), float(max(self.values))


Distribution = Uniform | Normal | LogUniform | Choice


class Sampler(enum.Enum):
    """How the unit-uniform design is drawn."""

    MONTE_CARLO = "monte_carlo"
    LATIN_HYPERCUBE = "latin_hypercube"
    SOBOL = "sobol"
    CORNERS = "corners"


def sample_rng(seed: int, k: int) -> np.random.Generator:
    """The generator of sample ``k``: child ``k`` of ``SeedSequence(seed)``. Identical to
    ``SeedSequence(seed).spawn(k + 1)[k]`` (the same ``spawn_key``) without spawning ``k``
    siblings first."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(k,)))


def noise_seed(seed: int, k: int) -> int:
    """A 32-bit seed for the sensor noise of sample ``k`` (its own stream, not the one that
    draws its parameters)."""
    ss = np.random.SeedSequence(seed, spawn_key=(k, 1))
    return int(ss.generate_state(1, np.uint32)[0])


def unit_design(
    sampler: Sampler, n: int, d: int, *, seed: int, indices: range | None = None
) -> FloatArray:
    """The ``(len(indices), d)`` unit-uniform design (rows ``indices``, default all ``n``).

    Monte Carlo: row ``k`` from :func:`sample_rng` (independent of ``n``). Latin hypercube:
    :class:`scipy.stats.qmc.LatinHypercube` of ``n`` points (the rows depend on ``n``).
    Sobol: scrambled :class:`scipy.stats.qmc.Sobol`, its first ``n`` points (a prefix of the
    same sequence for any ``n``). Corners: rows are the ``2^d`` corners (0/1), ``n`` ignored.
    """
    if sampler is Sampler.CORNERS:
        n = 2**d
    rows = range(n) if indices is None else indices
    if d == 0:
        return np.zeros((len(rows), 0))
    if sampler is Sampler.MONTE_CARLO:
        return np.array([sample_rng(seed, k).random(d) for k in rows]).reshape(len(rows), d)
    if sampler is Sampler.CORNERS:
        corners = np.array(list(itertools.product((0.0, 1.0), repeat=d)))
        return corners[list(rows)]
    if sampler is Sampler.LATIN_HYPERCUBE:
        full = stats.qmc.LatinHypercube(d=d, seed=np.random.default_rng(seed)).random(n)
    else:
        eng = stats.qmc.Sobol(d=d, scramble=True, seed=np.random.default_rng(seed))
        m = max(0, math.ceil(math.log2(max(n, 1))))
        full = eng.random_base2(m)[:n]  # balanced 2^m points, first n of them
    return full[list(rows)]


def corner_count(d: int) -> int:
    return 2**d


def to_values(
    dists: tuple[Distribution, ...], u: FloatArray, *, corners: bool = False
) -> FloatArray:
    """Parameter values of a unit design ``u`` (``(n, d)``): each column through its
    distribution's inverse CDF, or through its bounds for corners (0: low, 1: high)."""
    u = np.atleast_2d(np.asarray(u, float))
    out = np.empty_like(u)
    for j, dist in enumerate(dists):
        if corners:
            lo, hi = dist.bounds()
            out[:, j] = np.where(u[:, j] > 0.5, hi, lo)
        else:
            out[:, j] = dist.ppf(u[:, j])
    return out


__all__ = [
    "Choice",
    "Distribution",
    "LogUniform",
    "Normal",
    "Sampler",
    "Uniform",
    "corner_count",
    "noise_seed",
    "sample_rng",
    "to_values",
    "unit_design",
]
