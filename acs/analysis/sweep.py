"""Robustness sweeps: margins versus a parameter, worst case named.

:func:`margin_sweep` takes a *builder* — a callable that returns the :class:`FeedbackLoop` for
one parameter value (a hinge angle: the solar array turns once per orbit; a modal frequency
scale and damping; anything) — analyses every point with :func:`analyse_loop` and reduces the
:meth:`LoopAnalysis.summary` quantities (all "larger is better") to their worst case. Points
whose closed loop is unstable are listed separately and make every quantity's worst case
``-inf`` there, so an unstable corner is never hidden by a good average.

:func:`dispersed` builds the plant side of a modal dispersion: the same spacecraft with its
modal frequencies scaled (stiffness scaled, mode shapes kept) and/or damping replaced.

Example: margins over a full array rotation::

    def build(angle):
        lin, _ = linear_model(sc, hinge_angles={"panel": angle})
        return FeedbackLoop(lin.sys, controller, delay=0.05)

    sweep = margin_sweep(build, np.radians(np.arange(-170, 171, 10)),
                         parameters=("panel_angle_rad",))
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from acs.analysis.analyse import AnalysisSettings, LoopAnalysis, analyse_loop
from acs.analysis.loop import FeedbackLoop
from acs.analysis.results import Result
from acs.errors import AcsInputError
from acs.model.spec import Spacecraft


@dataclass(frozen=True, kw_only=True)
class SweepPoint(Result):
    """One parameter point: its values, stability and margin summary."""

    values: tuple[float, ...]
    stable: bool
    message: str
    summary: dict[str, float]


@dataclass(frozen=True, kw_only=True)
class WorstCase(Result):
    """Smallest value of a summary quantity over the sweep and where it occurs."""

    quantity: str
    value: float
    at: tuple[float, ...]


@dataclass(frozen=True, kw_only=True)
class SweepResult(Result):
    """Margins over a parameter sweep.

    Attributes
    ----------
    parameters : parameter names (with units, e.g. ``"panel_angle_rad"``).
    points : per point, in sweep order.
    worst : per summary quantity, its worst case (``-inf`` at an unstable point).
    unstable : parameter values whose closed loop is unstable.
    analyses : the full analyses (kept only with ``keep_analyses=True``; not exported).
    """

    parameters: tuple[str, ...]
    points: tuple[SweepPoint, ...]
    worst: tuple[WorstCase, ...]
    unstable: tuple[tuple[float, ...], ...]
    analyses: tuple[LoopAnalysis, ...] = field(default=(), metadata={"export": False})

    def worst_case(self, quantity: str) -> WorstCase:
        for w in self.worst:
            if w.quantity == quantity:
                return w
        raise KeyError(f"no quantity {quantity!r}; have {[w.quantity for w in self.worst]}")

    def series(self, quantity: str) -> tuple[np.ndarray, np.ndarray]:
        """Parameter values ``(npts, nparams)`` and the quantity (``nan`` where unstable)."""
        vals = np.array([p.values for p in self.points], float)
        q = np.array([p.summary.get(quantity, np.nan) for p in self.points], float)
        return vals, q


def margin_sweep(
    build: Callable[..., FeedbackLoop],
    values: Sequence[float] | Sequence[tuple[float, ...]],
    *,
    parameters: tuple[str, ...] = ("value",),
    settings: AnalysisSettings | None = None,
    keep_analyses: bool = False,
    analyse: Callable[..., LoopAnalysis] = analyse_loop,
) -> SweepResult:
    """Analyse ``build(*v)`` for every ``v`` in ``values`` and name the worst case.

    Parameters
    ----------
    build : returns the loop for one point (called with one argument per parameter).
    values : floats (one parameter) or tuples (several, e.g. ``(freq_scale, zeta)``).
    parameters : names of the parameters, for the results.
    settings : analysis settings (default: :class:`AnalysisSettings` without the
        flexible-mode assessment, which a dispersion sweep replaces).
    keep_analyses : also return each point's full :class:`LoopAnalysis`.
    analyse : ``analyse(loop, settings=...)`` of one point (default :func:`analyse_loop`;
        a caller may wrap it, e.g. to run it with one BLAS thread).
    """
    settings = settings or AnalysisSettings(flexible=None)
    pts, analyses = [], []
    if len(values) == 0:
        raise AcsInputError("margin_sweep: no parameter values given")
    for v in values:
        vv = tuple(float(x) for x in (v if isinstance(v, tuple | list | np.ndarray) else (v,)))
        if len(vv) != len(parameters):
            raise AcsInputError(
                f"margin_sweep: value {vv} has {len(vv)} entries for parameters {parameters}"
            )
        a = analyse(build(*vv), settings=settings)
        pts.append(
            SweepPoint(values=vv, stable=a.stability.stable, message=a.message, summary=a.summary())
        )
        if keep_analyses:
            analyses.append(a)
    keys: list[str] = []
    for p in pts:
        keys += [k for k in p.summary if k not in keys]
    worst = []
    for k in keys:
        cand = [(p.summary.get(k, -np.inf) if p.stable else -np.inf, p.values) for p in pts]
        val, at = min(cand, key=lambda t: t[0])
        worst.append(WorstCase(quantity=k, value=float(val), at=at))
    return SweepResult(
        parameters=tuple(parameters),
        points=tuple(pts),
        worst=tuple(worst),
        unstable=tuple(p.values for p in pts if not p.stable),
        analyses=tuple(analyses),
    )


def dispersed(
    sc: Spacecraft,
    *,
    freq_scale: float = 1.0,
    zeta: float | None = None,
    zeta_scale: float = 1.0,
    appendages: tuple[str, ...] | None = None,
) -> Spacecraft:
    """``sc`` with the cantilever modal frequencies of ``appendages`` (default: all) scaled
    by ``freq_scale`` (stiffness scaled, mode shapes and masses kept) and, if given, every
    modal damping ratio set to ``zeta``, else scaled by ``zeta_scale``."""
    if not np.isfinite(zeta_scale) or zeta_scale < 0.0:
        raise AcsInputError(f"zeta_scale must be >= 0, got {zeta_scale}")
    if not np.isfinite(freq_scale) or freq_scale <= 0.0:
        raise AcsInputError(f"freq_scale must be > 0, got {freq_scale}")
    names = {a.name for a in sc.appendages}
    for n in appendages or ():
        if n not in names:
            raise AcsInputError(f"no appendage {n!r}; have {sorted(names)}")
    new = []
    for app in sc.appendages:
        if appendages is not None and app.name not in appendages:
            new.append(app)
            continue
        m = app.modes
        z = m.zeta * zeta_scale if zeta is None else np.full_like(m.zeta, float(zeta))
        new.append(replace(app, modes=replace(m, Omega=m.Omega * freq_scale, zeta=z)))
    return replace(sc, appendages=tuple(new))


__all__ = ["SweepPoint", "SweepResult", "WorstCase", "dispersed", "margin_sweep"]
