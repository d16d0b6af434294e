"""Time-domain and sweep plots: step responses overlaid, margins versus a parameter."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from acs.analysis.sweep import SweepResult
from acs.analysis.time import StepComparison, TimeResponse, step_info
from acs.errors import AcsInputError
from acs.plotting._common import axes, new_figure
from acs.plotting._layout import plain_numbers


def plot_step(
    comparison: StepComparison, *, signals: Sequence[str] | None = None, ax: Axes | None = None
) -> Figure:
    """Overlay the responses of ``comparison``: the first (e.g. linear) dashed, the others
    solid, one colour per signal (default: the first response's signals)."""
    fig, a = axes(ax)
    first = comparison.responses[0]
    names = list(signals) if signals is not None else list(first.names)
    colours = {n: f"C{i % 10}" for i, n in enumerate(names)}
    for k, r in enumerate(comparison.responses):
        for n in names:
            if n not in r.names:
                if k == 0:
                    raise AcsInputError(f"{r.label}: no signal {n!r}; have {list(r.names)}")
                continue
            a.plot(
                r.t,
                r.signal(n),
                color=colours[n],
                lw=1.0 if k else 1.4,
                ls="--" if k == 0 else "-",
                label=f"{n} ({r.label})",
            )
    a.set_xlabel("time (s)")
    a.set_title(comparison.title)
    a.grid(True, lw=0.3)
    a.legend(fontsize=7, ncol=2)
    return fig


#: Axis labels (with units) of the sweep summary quantities.
QUANTITY_LABELS = {
    "phase_margin_deg": "phase margin (deg)",
    "gain_margin_db": "gain margin (dB)",
    "gain_reduction_margin_db": "gain-reduction margin (dB)",
    "delay_margin_s": "delay margin (s)",
    "modulus_margin": "modulus margin (–)",
    "disk_margin": "disk margin α (–)",
    "multiloop_disk_margin": "multiloop disk margin α (–)",
    "disk_gain_margin_db": "disk gain margin (dB)",
    "disk_phase_margin_deg": "disk phase margin (deg)",
}


def quantity_label(q: str) -> str:
    """``input.phase_margin_deg`` -> ``phase margin (deg)``, at the plant input."""
    point, _, key = q.partition(".")
    return QUANTITY_LABELS.get(key, key) + (f", {point}" if point and key else "")


def plot_margin_sweep(
    sweep: SweepResult,
    *,
    quantities: Sequence[str] = (
        "input.phase_margin_deg",
        "input.gain_margin_db",
        "input.multiloop_disk_margin",
    ),
    scale: float = 1.0,
    xlabel: str | None = None,
    requirements: Mapping[str, float] | None = None,
    title: str | None = None,
    ax: Axes | None = None,
) -> Figure:
    """Margins versus the (first) sweep parameter, times ``scale`` on the x axis (e.g.
    ``180/pi`` for an angle in rad); unstable points are marked with a red cross and the worst
    case of each quantity with a circle; ``requirements`` (quantity -> lower limit) drawn as
    red lines. Absolute y axes (no offset notation: a variation of 3e-5 deg is drawn as such),
    each with at least the requirement and a span of 5 % of its value. With ``ax`` all
    quantities share it; otherwise one row per quantity."""
    missing = [q for q in quantities if q not in {w.quantity for w in sweep.worst}]
    if missing:
        raise AcsInputError(
            f"sweep has no quantity {missing[0]!r}; have {[w.quantity for w in sweep.worst]}"
        )
    reqs = dict(requirements or {})
    if ax is None:
        fig = new_figure((7.0, 2.2 * len(quantities) + 0.8))
        axs = list(np.atleast_1d(fig.subplots(len(quantities), 1, sharex=True)))
    else:
        fig, _ = axes(ax)
        axs = [ax] * len(quantities)
    for q, a in zip(quantities, axs, strict=True):
        vals, y = sweep.series(q)
        x = vals[:, 0] * scale
        y = np.where(np.isfinite(y), y, np.nan)
        a.plot(x, y, ".-", lw=1.0, label=quantity_label(q))
        bad = np.array([not p.stable for p in sweep.points])
        if bad.any():
            a.plot(x[bad], np.zeros(bad.sum()), "rx", label="unstable")
        w = sweep.worst_case(q)
        if np.isfinite(w.value):
            a.plot(
                w.at[0] * scale,
                w.value,
                "o",
                mfc="none",
                color="k",
                ms=8,
                label=f"worst {w.value:.4g} at {w.at[0] * scale:.4g}",
            )
        if q in reqs:
            a.axhline(reqs[q], color="tab:red", lw=1.0, ls="--", label=f"requirement ≥ {reqs[q]:g}")
        fin = y[np.isfinite(y)]
        if fin.size:
            lo, hi = float(np.min(fin)), float(np.max(fin))
            if q in reqs:
                lo, hi = min(lo, reqs[q]), max(hi, reqs[q])
            pad = max(0.05 * max(abs(hi), abs(lo)), 0.1 * (hi - lo), 1e-12)
            a.set_ylim(lo - pad, hi + pad)
        plain_numbers(a)
        a.set_ylabel(quantity_label(q).split(",")[0], fontsize=8)
        a.grid(True, lw=0.3)
        a.legend(fontsize=6.5, loc="best")
    axs[0].set_title(title or f"margins versus {sweep.parameters[0]}")
    axs[-1].set_xlabel(xlabel or sweep.parameters[0])
    return fig


def plot_unit_step(
    responses: Sequence[TimeResponse], *, title: str, settle: float = 0.02, ax: Axes | None = None
) -> Figure:
    """Unit step responses (:func:`acs.analysis.time.unit_step`), the first response dashed,
    with MATLAB ``stepinfo`` of each signal of the last one annotated: rise 10-90 % (a bar at
    y = 0.5 between the instants), settling (a vertical line, the +-``settle`` band shaded)
    and overshoot (the peak marked); the figures in the legend."""
    fig, a = axes(ax, figsize=(7.5, 4.8))
    if not responses:
        raise AcsInputError("plot_unit_step needs at least one response")
    names = list(responses[-1].names)
    colours = {n: f"C{i % 10}" for i, n in enumerate(names)}
    a.axhspan(
        1 - settle, 1 + settle, color="0.5", alpha=0.15, lw=0, label=f"±{100 * settle:g} % band"
    )
    for k, r in enumerate(responses):
        last = k == len(responses) - 1
        for n in names:
            if n not in r.names:
                continue
            y = r.signal(n)
            label = f"{n} ({r.label})"
            if last:
                si = step_info(r.t, y, settle=settle)
                label += (
                    f": rise {_s(si.rise_time)}, settling {_s(si.settling_time)}, "
                    f"overshoot {si.overshoot_percent:.3g} %"
                )
                _mark_info(a, r.t, y, si, colours[n])
            a.plot(
                r.t,
                y,
                color=colours[n],
                lw=1.3 if last else 1.0,
                ls="-" if last else "--",
                label=label,
            )
    a.axhline(1.0, color="k", lw=0.6)
    a.set_xlabel("time (s)")
    a.set_ylabel("normalised response (–)")
    a.set_title(title)
    a.grid(True, lw=0.3)
    a.legend(fontsize=6.5, loc="lower right")
    return fig


def _s(v: float | None) -> str:
    return "–" if v is None else f"{v:.3g} s"


def _mark_info(a: Axes, t: np.ndarray, y: np.ndarray, si, colour: str) -> None:  # noqa: ANN001
    t0 = t - t[0]
    lo = np.flatnonzero(y >= 0.1)
    if si.rise_time is not None and lo.size:
        t10 = float(np.interp(0.1, y[: lo[0] + 1], t0[: lo[0] + 1])) if lo[0] > 0 else 0.0
        a.plot(
            [t10, t10 + si.rise_time],
            [0.5, 0.5],
            color=colour,
            lw=3,
            alpha=0.5,
            solid_capstyle="butt",
        )
    if si.settling_time is not None:
        a.axvline(si.settling_time, color=colour, lw=0.8, ls=":")
    if si.overshoot_percent > 0:
        a.plot(si.peak_time, float(np.max(y)), "^", color=colour, ms=5)


__all__ = ["plot_margin_sweep", "plot_step", "plot_unit_step", "quantity_label"]
