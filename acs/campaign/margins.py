"""The loop analysis a campaign sample needs, and nothing more.

:func:`acs.analysis.analyse_loop` computes everything a review shows: per channel the
classical and disk margins, the sensitivity and complementary peaks and bandwidths, the
multiloop disk margin, the singular-value peaks, on a grid refined for plots. A campaign
evaluates a handful of requirements per sample, so :func:`campaign_analysis` computes
only what they read (:func:`acs.review.requirements.evaluate_loop_requirement` then
evaluates them unchanged):

* the closed-loop stability (always);
* per channel, loop-at-a-time at the plant input, the classical margins (gain, phase,
  modulus, delay margin: :func:`acs.analysis.margins.classical_margins`, every crossing
  refined to root precision as in a review) when a requirement asks for one of them, and
  the disk margin (:func:`acs.analysis.disk.siso_disk_margin`) when one asks for it;
* the flexible-mode assessment at the sample's own frequencies when a flexible
  requirement is evaluated;

on the analysis grid of :func:`acs.analysis.analyse.loop_grid` with a coarser base grid
(:data:`CAMPAIGN_GRID`: the clusters at lightly damped poles and zeros and the bisection to
20 deg / 3 dB steps are kept, so every crossing is still bracketed; the crossings and the
minimum of ``|1 + L|`` are then refined on the loop function itself, not on the grid).
A requirement on the multiloop forms (``loops = ["mimo"]`` or ``"mimo_io"``) makes the
sample use the full :func:`analyse_loop`. The tests compare both paths on perturbed
samples of the bundled campaign.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import cast

import numpy as np
import scipy.linalg as sla

from acs.analysis import AnalysisSettings, FeedbackLoop, LoopAnalysis, LoopPoint, analyse_loop
from acs.analysis.analyse import LoopPointAnalysis, _limit, bare_analysis, loop_grid
from acs.analysis.disk import DiskMargin, siso_disk_margin
from acs.analysis.flexible import flexible_modes
from acs.analysis.grid import GridSpec, to_continuous
from acs.analysis.loop import Stability, loop_at_a_time
from acs.analysis.margins import ClassicalMargins, classical_margins
from acs.design.spec import Quantity, Requirement

#: Base grid of a campaign sample: 120 log points instead of 500 (the clusters at the
#: lightly damped features and the step-bounded bisection are what bracket the crossings).
CAMPAIGN_GRID = GridSpec(n_log=60, points_per_bandwidth=2, span=4.0, max_phase_step_deg=30.0)

CLASSICAL = frozenset(
    {
        Quantity.GAIN_MARGIN_DB,
        Quantity.PHASE_MARGIN_DEG,
        Quantity.MODULUS_MARGIN,
        Quantity.DELAY_MARGIN_S,
    }
)


@dataclass(frozen=True, kw_only=True)
class ChannelMargins:
    """The margins of one channel a campaign needs (``None``: not asked for)."""

    channel: str
    classical: ClassicalMargins | None = None
    disk: DiskMargin | None = None


@dataclass(frozen=True, kw_only=True)
class PointMargins:
    """Stand-in of :class:`LoopPointAnalysis` for the requirement evaluation (channels only)."""

    at: LoopPoint
    channels: tuple[ChannelMargins, ...]

    def channel(self, name: str) -> ChannelMargins:
        for c in self.channels:
            if c.channel == name:
                return c
        raise KeyError(f"no channel {name!r}; have {[c.channel for c in self.channels]}")


def needs_full(requirements: Sequence[Requirement]) -> bool:
    """Whether a requirement reads a multiloop form (only the full analysis has it)."""
    return any(
        loop in ("mimo", "mimo_io")
        for r in requirements
        if r.quantity is not Quantity.FLEXIBLE_ATTENUATION_DB
        for loop in r.loops
    )


def campaign_analysis(
    loop: FeedbackLoop,
    requirements: Sequence[Requirement],
    *,
    flexible: object | None = None,
    grid: GridSpec = CAMPAIGN_GRID,
) -> LoopAnalysis:
    """The analysis of ``loop`` that the loop ``requirements`` read, and nothing more:
    stability always, the classical and disk margins at the plant input when a requirement
    asks for them, the flexible-mode assessment when one is evaluated (the full
    :func:`~acs.analysis.analyse_loop` when a requirement needs more). ``flexible``: the
    :class:`acs.analysis.ModeUncertainty` of the flexible-mode assessment (None: none)."""
    if needs_full(requirements):
        return analyse_loop(
            loop,
            settings=AnalysisSettings(points=(LoopPoint.INPUT,), flexible=flexible),  # type: ignore[arg-type]
        )
    settings = AnalysisSettings(points=(LoopPoint.INPUT,), flexible=flexible, grid=grid)  # type: ignore[arg-type]
    base = bare_analysis(loop, settings)
    stab, modes = base.stability, base.plant_modes
    if not stab.stable:
        return replace(base, message="closed loop unstable; no margins")
    qs = {r.quantity for r in requirements}
    point = None
    if qs & (CLASSICAL | {Quantity.DISK_MARGIN_DB}):
        point = _point(loop, stab, settings, classical=bool(qs & CLASSICAL),
                       disk=Quantity.DISK_MARGIN_DB in qs)  # fmt: skip
    flex = (
        flexible_modes(loop, at=settings.flexible_at, uncertainty=flexible, modes=modes)  # type: ignore[arg-type]
        if flexible is not None
        else None
    )
    return replace(base, input=cast(LoopPointAnalysis, point), flexible=flex)


def input_features(loop: FeedbackLoop, stab: Stability) -> np.ndarray:
    """The poles and zeros (s plane) the grid of the plant-input channels must resolve:
    those of :func:`acs.analysis.analyse._features` at the plant input only (open-loop,
    closed-loop and loop-at-a-time poles, the diagonal channels' antiresonances), each
    conjugate pair and each repeat within 1e-9 relative kept once (their clusters would
    coincide)."""
    at = LoopPoint.INPUT
    pts = [loop.P.all_poles, loop.K.all_poles, np.array(stab.poles, complex)]
    pts += [loop.partial_loop_poles(at, j) for j in range(len(loop.channels(at)))]
    A, B, C, D = (
        np.asarray(m, float) for m in (loop.plant.A, loop.plant.B, loop.plant.C, loop.plant.D)
    )
    n = A.shape[0]
    for j in range(min(B.shape[1], C.shape[0]) if 0 < n <= 2000 else 0):
        pencil_a = np.block([[A, B[:, [j]]], [C[[j], :], D[[j]][:, [j]]]])
        pencil_b = np.zeros_like(pencil_a)
        pencil_b[:n, :n] = np.eye(n)
        with np.errstate(all="ignore"):
            z = sla.eigvals(pencil_a, pencil_b)
        pts.append(z[np.isfinite(z)])
    s = np.concatenate(pts)
    s = to_continuous(s, loop.dt) if loop.dt else s
    s = s[np.isfinite(s)]
    s = s.real + 1j * np.abs(s.imag)
    s = s[np.lexsort((s.imag, s.real))]
    keep = np.ones(s.size, bool)
    last = None
    for i, p in enumerate(s):
        if last is not None and abs(p - last) <= 1e-9 * max(abs(p), 1e-300):
            keep[i] = False
        else:
            last = p
    return s[keep]


def _point(
    loop: FeedbackLoop, stab: Stability, settings: AnalysisSettings, *, classical: bool, disk: bool
) -> PointMargins:
    at = LoopPoint.INPUT
    omega, L = loop_grid(loop, at, input_features(loop, stab), settings.grid)  # type: ignore[arg-type]
    chans = []
    for j, name in enumerate(loop.channels(at)):
        on_grid = loop_at_a_time(L, j)

        def f(w: np.ndarray, j: int = j, on_grid: np.ndarray = on_grid) -> np.ndarray:
            if w is omega:  # the grid's values, computed once
                return on_grid
            return loop_at_a_time(loop.loop_response(w, at), j)

        label = f"{at.value}/{name}"
        cm = (
            classical_margins(
                f,
                omega,
                name=label,
                dt=loop.dt,
                l_inf=_limit(loop, at, j),
                floor_db=settings.phase_crossing_floor_db,
            )  # fmt: skip
            if classical
            else None
        )
        dm = None
        if disk:
            dm = siso_disk_margin(f, omega, skew=settings.skew, name=label, channel=name)
        chans.append(ChannelMargins(channel=name, classical=cm, disk=dm))
    return PointMargins(at=at, channels=tuple(chans))


__all__ = ["CAMPAIGN_GRID", "ChannelMargins", "PointMargins", "campaign_analysis", "needs_full"]
