"""Worst-case search of one quantity over the uncertainty box.

The quantity ``f(x)`` (a margin: smaller is worse; a "max" requirement is searched on
``-value``) is evaluated at the corners of the box, then a bounded local optimisation
(derivative-free Powell, :func:`scipy.optimize.minimize`, in coordinates scaled to the unit
box) starts from the worst corner and from each given start (the worst Monte Carlo
samples). A point whose evaluation raises or has no value (an unstable loop) is the worst
possible, ``-inf``. (:func:`sensitivity_corner` guesses a further start from the samples'
rank correlations.) The worst point found is returned with its value, so it can be
re-evaluated on its own (``acs campaign --sample`` of a campaign whose box is that point,
or :meth:`acs.campaign.evaluate.Evaluator.results`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import optimize


@dataclass(frozen=True, kw_only=True)
class WorstPoint:
    """The worst point of a search: ``x`` (parameter values), ``value`` (of ``f``), where it
    was found (``origin``: ``"corner"``, ``"start k"`` or ``"local from ..."``) and how many
    evaluations the search used."""

    x: np.ndarray
    value: float
    origin: str
    evaluations: int


def worst_case(
    f: Callable[[np.ndarray], float],
    bounds: np.ndarray,
    *,
    starts: Sequence[np.ndarray] = (),
    corners: bool = True,
    max_evaluations: int = 60,
    corner_values: Sequence[float] | None = None,
) -> WorstPoint:
    """Minimise ``f`` over the box ``bounds`` (``(d, 2)``; module docstring).

    ``corner_values``: ``f`` at the corners, in :func:`box_corners` order, when already
    computed (e.g. in parallel); ``max_evaluations`` bounds each local search.
    """
    b = np.asarray(bounds, float)
    lo, span = b[:, 0], b[:, 1] - b[:, 0]
    free = span > 0
    n_eval = 0

    def safe(x: np.ndarray) -> float:
        nonlocal n_eval
        n_eval += 1
        try:
            v = float(f(x))
        except Exception:  # noqa: BLE001 - a raising point is the worst point
            return -math.inf
        return -math.inf if math.isnan(v) else v

    cands: list[tuple[float, np.ndarray, str]] = []
    if corners:
        pts = box_corners(b)
        vals = list(corner_values) if corner_values is not None else [safe(p) for p in pts]
        cands += [(v, p, "corner") for v, p in zip(vals, pts, strict=True)]
    cands += [
        (safe(np.asarray(s, float)), np.asarray(s, float), f"start {i}")
        for i, s in enumerate(starts)
    ]
    corner_cands = [c for c in cands if c[2] == "corner"]
    seeds = [min(corner_cands, key=lambda t: t[0])] if corner_cands else []
    seeds += [c for c in cands if c[2] != "corner"]
    best = min(cands, key=lambda t: t[0]) if cands else (math.inf, lo.copy(), "none")
    if not np.any(free):
        return WorstPoint(x=best[1], value=best[0], origin=best[2], evaluations=n_eval)

    def full(z: np.ndarray) -> np.ndarray:
        x = lo.copy()
        x[free] = lo[free] + span[free] * np.clip(z, 0.0, 1.0)
        return x

    for v0, x0, origin in seeds:
        if not math.isfinite(v0):
            continue  # already the worst possible
        z0 = (x0[free] - lo[free]) / span[free]
        res = optimize.minimize(
            lambda z: safe(full(z)),
            np.clip(z0, 0.0, 1.0),
            method="Powell",
            bounds=[(0.0, 1.0)] * int(free.sum()),
            options={"maxfev": max_evaluations, "xtol": 1e-9, "ftol": 1e-12},
        )
        x = full(res.x)
        v = safe(x)
        if v < best[0]:
            best = (v, x, f"local from {origin}")
    return WorstPoint(x=best[1], value=best[0], origin=best[2], evaluations=n_eval)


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


def box_corners(bounds: np.ndarray) -> list[np.ndarray]:
    """The ``2^d`` corners of ``bounds``, the first parameter varying slowest."""
    b = np.asarray(bounds, float)
    return [np.array(c) for c in itertools.product(*[(lo, hi) for lo, hi in b])]


__all__ = ["WorstPoint", "box_corners", "sensitivity_corner", "worst_case"]
