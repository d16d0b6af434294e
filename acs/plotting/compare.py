"""Overlays of several designs' analyses (``acs report A.toml B.toml --compare``): one colour
per design, one line style per loop channel."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

from acs.analysis.analyse import LoopAnalysis
from acs.analysis.loop import LoopPoint
from acs.analysis.time import TimeResponse
from acs.errors import AcsInputError
from acs.plotting._common import new_figure, point
from acs.plotting._layout import FrequencyUnit, frequency_range, magnitude_limits
from acs.plotting.frequency import _db, _phase, _wrapped

STYLES = ("-", "--", ":", "-.")


def plot_bode_overlay(
    analyses: Sequence[LoopAnalysis],
    *,
    at: LoopPoint = LoopPoint.INPUT,
    unit: str | FrequencyUnit = FrequencyUnit.HZ,
) -> Figure:
    """Loop-at-a-time Bode diagrams of several designs at ``at``; the frequency range spans
    every design's (:mod:`acs.plotting._layout`), each design's phase margin in the legend."""
    if len(analyses) < 2:
        raise AcsInputError(f"an overlay needs at least two designs, got {len(analyses)}")
    u = FrequencyUnit.of(unit)
    fig = new_figure((7.5, 6.2))
    am, ap = fig.subplots(2, 1, sharex=True)
    pas = [point(a, at) for a in analyses]
    ranges = [
        frequency_range(a, pa, list(range(len(pa.channels))))
        for a, pa in zip(analyses, pas, strict=True)
    ]
    wmin, wmax = min(r[0] for r in ranges), max(r[1] for r in ranges)
    mags = []
    for k, (a, pa) in enumerate(zip(analyses, pas, strict=True)):
        colour = f"C{k % 10}"
        sel = (pa.omega >= wmin) & (pa.omega <= wmax)
        f = pa.omega[sel] * u.scale
        for j, ch in enumerate(pa.channels):
            lj = pa.channel_L[sel, j]
            mags.append(_db(lj))
            pm = ch.classical.phase_margin_deg
            am.semilogx(
                f,
                mags[-1],
                color=colour,
                ls=STYLES[j % len(STYLES)],
                lw=1.0,
                label=f"{a.name} {ch.channel} (PM {pm:.3g}°)",
            )
            ap.semilogx(f, _wrapped(_phase(lj)), color=colour, ls=STYLES[j % len(STYLES)], lw=1.0)
    am.axhline(0.0, color="k", lw=0.6)
    ap.axhline(-180.0, color="k", lw=0.6, ls="--")
    am.set_xlim(wmin * u.scale, wmax * u.scale)
    am.set_ylim(*magnitude_limits(mags))
    ap.set_ylim(-360.0, 0.0)
    ap.set_yticks(np.arange(-360, 1, 90))
    am.set_ylabel("|L| (dB)")
    ap.set_ylabel("phase (deg)")
    ap.set_xlabel(u.label)
    am.set_title(f"{' vs '.join(a.name for a in analyses)}: open loop at the plant {at.value}")
    am.legend(fontsize=6, loc="lower left", ncol=2)
    for x in (am, ap):
        x.grid(True, which="both", lw=0.3)
    return fig


def plot_step_overlay(steps: Sequence[tuple[str, TimeResponse]], *, title: str) -> Figure:
    """Unit step responses of several designs (``(design name, response)``), one colour per
    design, one line style per signal."""
    if len(steps) < 2:
        raise AcsInputError(f"an overlay needs at least two designs, got {len(steps)}")
    fig = new_figure((7.5, 4.5))
    a = fig.add_subplot()
    for k, (name, r) in enumerate(steps):
        for j, n in enumerate(r.names):
            a.plot(
                r.t,
                r.y[:, j],
                color=f"C{k % 10}",
                ls=STYLES[j % len(STYLES)],
                lw=1.0,
                label=f"{name} {n}",
            )
    a.axhline(1.0, color="k", lw=0.6)
    a.set_xlabel("time (s)")
    a.set_ylabel("normalised response (–)")
    a.set_title(title)
    a.grid(True, lw=0.3)
    a.legend(fontsize=6.5, loc="lower right", ncol=2)
    return fig


__all__ = ["plot_bode_overlay", "plot_step_overlay"]
