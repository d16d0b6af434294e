"""Worst-case search of one quantity over the uncertainty box.

The quantity ``f(x)`` (a margin: smaller is worse; a "max" requirement is searched on
``-value``) is evaluated at the corners of the box; then, when asked (:class:`GlobalSearch`),
a global phase: differential evolution (:func:`scipy.optimize.differential_evolution`,
``updating="deferred"``: each generation is one batch of independent evaluations, handed
to ``evaluate_many``, e.g. a Dask cluster) from a population seeded with the worst corners
and the given starts (the worst Monte Carlo samples) and filled by a scrambled Sobol
design; then a bounded local optimisation (derivative-free Powell,
:func:`scipy.optimize.minimize`, in coordinates scaled to the unit box) polishes from the
worst corner, from each given start and from the best point of the global phase. A point
whose evaluation raises or has no value (an unstable loop) is the worst possible, ``-inf``.

A *periodic* parameter (a hinge angle over a full turn) has its two bounds at the same
physical point: its corners are not duplicated (the low bound only) and the local search
wraps it instead of stopping at a bound.

Every random choice comes from :attr:`GlobalSearch.seed`, and a batch's values do not
depend on where or in which order they are computed, so the result is the same in-process
and on any number of workers. (:func:`sensitivity_corner` guesses a further start from the
samples' rank correlations.) The worst point found is returned with its value, evaluated
by ``f`` itself in the calling process, so it can be re-evaluated on its own
(``acs campaign --worst``, or :meth:`acs.campaign.evaluate.Evaluator.results`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import optimize
from scipy.stats import qmc

#: ``evaluate_many(xs)``: ``f`` at each point of ``xs``, in order (None or NaN: no value).
Batch = Callable[[Sequence[np.ndarray]], Sequence[float | None]]

#: The differential evolution sees an unstable point (``-inf``) as this finite value.
_WORST_FINITE = -1e100  # its square (the convergence measure) stays finite


@dataclass(frozen=True, kw_only=True)
class WorstPoint:
    """The worst point of a search: ``x`` (parameter values), ``value`` (of ``f``), where it
    was found (``origin``: ``"corner"``, ``"start k"``, ``"global"`` or ``"local from ..."``)
    and how many evaluations the search used (``global_evaluations`` of them in the global
    phase)."""

    x: np.ndarray
    value: float
    origin: str
    evaluations: int
    global_evaluations: int = 0


@dataclass(frozen=True, kw_only=True)
class GlobalSearch:
    """The global phase: differential evolution of ``population`` members (0: ``10 d``,
    at most a fifth of the budget, at least 5) for ``evaluations`` evaluations of ``f``
    (rounded down to whole generations, at least one), its random numbers from ``seed``."""

    evaluations: int
    population: int = 0
    seed: int | tuple[int, ...] = 0

    def members(self, d: int) -> int:
        """The population size for ``d`` free parameters."""
        if self.population:
            return self.population
        return max(5, min(10 * d, self.evaluations // 5))


def worst_case(
    f: Callable[[np.ndarray], float],
    bounds: np.ndarray,
    *,
    starts: Sequence[np.ndarray] = (),
    corners: bool = True,
    max_evaluations: int = 60,
    corner_values: Sequence[float] | None = None,
    periodic: Sequence[bool] = (),
    global_search: GlobalSearch | None = None,
    evaluate_many: Batch | None = None,
) -> WorstPoint:
    """Minimise ``f`` over the box ``bounds`` (``(d, 2)``; module docstring).

    ``corner_values``: ``f`` at the corners, in :func:`box_corners` order (with
    ``periodic``), when already computed (e.g. in parallel); ``max_evaluations`` bounds each
    local search; ``periodic[j]``: parameter ``j`` spans one period; ``evaluate_many``:
    evaluates the global phase's batches (default: ``f`` on each point in turn).
    """
    b = np.asarray(bounds, float)
    lo, span = b[:, 0], b[:, 1] - b[:, 0]
    free = span > 0
    wrap = np.zeros(len(b), bool)
    wrap[: len(periodic)] = np.asarray(periodic, bool)
    count = [0, 0]  # evaluations: all, global phase

    def value(v: float | None) -> float:
        return -math.inf if v is None or math.isnan(v) else float(v)

    def safe(x: np.ndarray) -> float:
        count[0] += 1
        try:
            return value(f(x))
        except Exception:  # noqa: BLE001 - a raising point is the worst point
            return -math.inf

    def many(xs: list[np.ndarray]) -> list[float]:
        count[1] += len(xs)
        if evaluate_many is None:
            return [safe(x) for x in xs]
        count[0] += len(xs)
        out = [value(v) for v in evaluate_many(xs)]
        if len(out) != len(xs):
            raise RuntimeError(f"evaluate_many returned {len(out)} values for {len(xs)} points")
        return out

    cands: list[tuple[float, np.ndarray, str]] = []
    if corners:
        pts = box_corners(b, wrap)
        vals = list(corner_values) if corner_values is not None else [safe(p) for p in pts]
        cands += [(v, p, "corner") for v, p in zip(vals, pts, strict=True)]
    cands += [
        (safe(np.asarray(s, float)), np.asarray(s, float), f"start {i}")
        for i, s in enumerate(starts)
    ]
    corner_cands = sorted((c for c in cands if c[2] == "corner"), key=lambda t: t[0])
    seeds = corner_cands[:1] + [c for c in cands if c[2] != "corner"]
    if global_search is not None and global_search.evaluations > 0 and np.any(free):
        prior = [c[1] for c in sorted(cands, key=lambda t: t[0])]
        found = _global_phase(many, b, free, global_search, prior)
        cands.append((found[0], found[1], "global"))
        seeds.append(cands[-1])
    best = min(cands, key=lambda t: t[0]) if cands else (math.inf, lo.copy(), "none")
    if np.any(free):
        best = _polish(safe, b, free, wrap, seeds, best, max_evaluations)
    if best[2] in ("global", "corner") and math.isfinite(best[0]):
        best = (safe(best[1]), best[1], best[2])  # a batch's value: by f itself, here
    return WorstPoint(
        x=best[1], value=best[0], origin=best[2], evaluations=count[0],
        global_evaluations=count[1],
    )  # fmt: skip


def _polish(
    safe: Callable[[np.ndarray], float],
    b: np.ndarray,
    free: np.ndarray,
    wrap: np.ndarray,
    seeds: list[tuple[float, np.ndarray, str]],
    best: tuple[float, np.ndarray, str],
    max_evaluations: int,
) -> tuple[float, np.ndarray, str]:
    """Powell from each seed in the unit box of the free parameters (periodic ones
    unbounded and wrapped); the best of ``best`` and the polished points."""
    lo, span = b[:, 0], b[:, 1] - b[:, 0]
    periodic = wrap[free]

    def full(z: np.ndarray) -> np.ndarray:
        x = lo.copy()
        x[free] = lo[free] + span[free] * np.where(periodic, np.mod(z, 1.0), np.clip(z, 0.0, 1.0))
        return x

    box = [(None, None) if p else (0.0, 1.0) for p in periodic]
    for v0, x0, origin in seeds:
        if not math.isfinite(v0):
            continue  # already the worst possible
        # the best point Powell evaluated (with bounds its final point may be a worse one)
        seen = [v0, x0]

        def g(z: np.ndarray, seen: list = seen) -> float:
            x = full(z)
            v = safe(x)
            if v < seen[0]:
                seen[:] = [v, x]
            return v

        z0 = (x0[free] - lo[free]) / span[free]
        optimize.minimize(
            g,
            np.clip(z0, 0.0, 1.0),
            method="Powell",
            bounds=box,
            options={"maxfev": max_evaluations, "xtol": 1e-9, "ftol": 1e-12},
        )
        if seen[0] < best[0]:
            best = (seen[0], seen[1], f"local from {origin}")
    return best


def _global_phase(
    many: Callable[[list[np.ndarray]], list[float]],
    b: np.ndarray,
    free: np.ndarray,
    g: GlobalSearch,
    prior: list[np.ndarray],
) -> tuple[float, np.ndarray]:
    """Differential evolution over the free parameters' unit box, each generation one call
    of ``many``; the initial population is the ``prior`` points (worst first, at most half
    of it) then a scrambled Sobol design. Returns the best ``(value, x)`` evaluated."""
    lo, span = b[:, 0], b[:, 1] - b[:, 0]
    d = int(free.sum())
    n = g.members(d)
    rng = np.random.default_rng(np.random.SeedSequence(g.seed))
    seeded = [np.clip((x[free] - lo[free]) / span[free], 0.0, 1.0) for x in prior[: n // 2]]
    sobol = qmc.Sobol(d, scramble=True, rng=rng).random_base2(max(1, math.ceil(math.log2(n))))
    init = np.vstack([*seeded, sobol[: n - len(seeded)]]) if seeded else sobol[:n]
    best: list = [math.inf, lo.copy()]

    def full(z: np.ndarray) -> np.ndarray:
        x = lo.copy()
        x[free] = lo[free] + span[free] * np.clip(z, 0.0, 1.0)
        return x

    def mapper(_func: object, zs: Sequence[np.ndarray]) -> list[float]:
        xs = [full(np.asarray(z, float)) for z in zs]
        vals = many(xs)
        for v, x in zip(vals, xs, strict=True):
            if v < best[0]:
                best[:] = [v, x]
        return [max(v, _WORST_FINITE) for v in vals]

    def stop(intermediate_result: optimize.OptimizeResult) -> None:
        if best[0] == -math.inf:
            raise StopIteration  # unstable: nothing is worse

    optimize.differential_evolution(
        _never_called, [(0.0, 1.0)] * d, init=init, rng=rng, updating="deferred",
        workers=mapper, polish=False, tol=0.0, atol=0.0, maxiter=max(0, g.evaluations // n - 1),
        callback=stop,
    )  # fmt: skip
    return best[0], best[1]


def _never_called(z: np.ndarray) -> float:  # pragma: no cover - the mapper evaluates
    raise AssertionError("the global phase evaluates through its map")


def sensitivity_corner(
    x: np.ndarray, bounds: np.ndarray, rho: Sequence[float], *, threshold: float = 0.2
) -> np.ndarray:
    """A start guessed from the rank correlations ``rho`` of the quantity (to be minimised)
    with each parameter: a parameter with ``|rho| >= threshold`` moves to the bound that
    lowers the quantity (``rho > 0``: its low bound), the others keep their value in ``x``
    (the worst sample). One evaluation that finds the worst corner of a monotone quantity."""
    b = np.asarray(bounds, float)
    out = np.asarray(x, float).copy()
    for j, r in enumerate(rho):
        if math.isfinite(r) and abs(r) >= threshold:
            out[j] = b[j, 0] if r > 0 else b[j, 1]
    return out


def box_corners(bounds: np.ndarray, periodic: Sequence[bool] = ()) -> list[np.ndarray]:
    """The corners of ``bounds``, the first parameter varying slowest: ``2^d``, or
    ``2^(d - p)`` with ``p`` periodic parameters (their low bound only: the high one is the
    same point)."""
    b = np.asarray(bounds, float)
    wrap = list(periodic) + [False] * (len(b) - len(periodic))
    return [
        np.array(c)
        for c in itertools.product(
            *[(lo,) if w else (lo, hi) for (lo, hi), w in zip(b, wrap, strict=True)]
        )
    ]


def periodic_parameters(names: Sequence[str], bounds: np.ndarray) -> list[bool]:
    """Which parameters span exactly one turn: an angle in degrees (``..._deg``) whose
    bounds are 360 apart."""
    b = np.asarray(bounds, float)
    return [
        n.endswith("_deg") and abs((hi - lo) - 360.0) <= 1e-9 * 360.0
        for n, (lo, hi) in zip(names, b, strict=True)
    ]


__all__ = [
    "Batch",
    "GlobalSearch",
    "WorstPoint",
    "box_corners",
    "periodic_parameters",
    "sensitivity_corner",
    "worst_case",
]
