"""Frequency-domain plots of a :class:`acs.analysis.LoopAnalysis`.

Every function takes the analysis (and keyword options) and returns a
:class:`matplotlib.figure.Figure`; pass ``ax`` to draw into existing axes. Curves are the
loop-at-a-time responses stored in the analysis (the mode-resolving grid), so a lightly
damped peak is drawn as computed, not re-sampled.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import to_hex
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Rectangle
from matplotlib.text import Text

from acs.analysis.analyse import LoopAnalysis
from acs.analysis.disk import DiskMargin, disk_gain_phase
from acs.analysis.freqresp import PlantMode
from acs.analysis.loop import LoopPoint
from acs.plotting._common import axes, axes_pair, channel_indices, point
from acs.plotting._layout import FrequencyUnit, declutter, frequency_range, magnitude_limits

HZ = 1.0 / (2.0 * np.pi)


def _db(x: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore"):
        return 20.0 * np.log10(np.abs(x))


def _phase(x: np.ndarray) -> np.ndarray:
    """Unwrapped phase (deg), shifted by a multiple of 360 so the low end lies in (-360, 0]."""
    ph = np.degrees(np.unwrap(np.angle(x)))
    finite = ph[np.isfinite(ph)]
    if finite.size:
        ph = ph - 360.0 * np.ceil(finite[0] / 360.0)
    return ph


def _wrapped(ph: np.ndarray) -> np.ndarray:
    """Phase wrapped into (-360, 0] with the wrap jumps broken (NaN) so no vertical lines."""
    out = -np.mod(-ph, 360.0)
    jump = np.abs(np.diff(out)) > 180.0
    out = out.copy()
    out[1:][jump] = np.nan
    return out


@dataclass(frozen=True, kw_only=True)
class RequirementBand:
    """A requirement drawn on a magnitude plot: over ``omega_lo..omega_hi`` (rad/s) the loop
    gain must stay below ``level_db`` (e.g. a mode's gain-stabilisation level over its
    frequency dispersion band); the region above is shaded."""

    omega_lo: float
    omega_hi: float
    level_db: float
    label: str = ""


def _mode_levels(analysis: LoopAnalysis, pa, idx: list[int]) -> dict[str, float]:  # noqa: ANN001
    w = pa.omega
    out = {}
    for m in analysis.plant_modes:
        i = int(np.argmin(np.abs(w - _shown_omega(m))))
        lo, hi = max(i - 3, 0), min(i + 4, w.size)
        out[m.name] = float(np.max(_db(pa.channel_L[lo:hi][:, idx])))
    return out


def _shown_omega(m: PlantMode) -> float:
    """Where a mode shows on the loop's frequency axis: its folded image when aliased."""
    return m.folded_omega if m.aliased and np.isfinite(m.folded_omega) else m.omega


def _mark_modes(
    analysis: LoopAnalysis,
    axs: Sequence[Axes],
    wmin: float,
    wmax: float,
    unit: FrequencyUnit,
    level: dict[str, float] | None = None,
    *,
    label_floor_db: float = -40.0,
    max_labels: int = 12,
) -> list[Text]:
    """Dotted lines at the plant modes (aliased ones at their folded image, dash-dotted);
    names on those whose loop gain is above ``label_floor_db``, strongest first (the order
    :func:`declutter` keeps them in)."""
    shown = [m for m in analysis.plant_modes if wmin <= _shown_omega(m) <= wmax]
    labelled = [m for m in shown if level is None or level.get(m.name, 0.0) > label_floor_db]
    labelled = sorted(labelled, key=lambda m: -(level or {}).get(m.name, 0.0))[:max_labels]
    k = unit.scale
    for m in shown:
        for a in axs:
            a.axvline(
                _shown_omega(m) * k, color="0.6", lw=0.6, ls="-." if m.aliased else ":", zorder=0
            )
    out: list[Text] = []
    for m in labelled:
        tag = f"{m.name} {m.freq_hz:.3g} Hz" + (" (aliased)" if m.aliased else "")
        out.append(
            axs[0].annotate(
                tag,
                xy=(_shown_omega(m) * k, 1.0),
                xycoords=("data", "axes fraction"),
                rotation=90,
                va="top",
                ha="right",
                fontsize=6,
                color="0.35",
                xytext=(0, -3),
                textcoords="offset points",
            )
        )
    return out


def _shade(ax: Axes, bands: Sequence[RequirementBand], unit: FrequencyUnit, top: float) -> None:
    """Shade the forbidden region (above each band's level) and say so once in the legend."""
    for i, b in enumerate(bands):
        ax.fill_between(
            [b.omega_lo * unit.scale, b.omega_hi * unit.scale],
            [b.level_db, b.level_db],
            [top, top],
            color="tab:red",
            alpha=0.12,
            lw=0,
            label=(b.label or "requirement") if i == 0 else None,
            zorder=0.5,
        )
        ax.hlines(
            b.level_db, b.omega_lo * unit.scale, b.omega_hi * unit.scale, color="tab:red", lw=0.8
        )


def _margin_legend(ch) -> str:  # noqa: ANN001
    """``T_x: GM 17.2 dB @ 0.3 Hz, PM 52.1° @ 0.04 Hz`` (MATLAB's margin title, per loop)."""
    m = ch.classical
    parts = [ch.channel + ":"]
    if m.gain_margin_omega is not None and np.isfinite(m.gain_margin_db):
        parts.append(f"GM {m.gain_margin_db:.3g} dB @ {m.gain_margin_omega * HZ:.3g} Hz,")
    else:
        parts.append("GM ∞,")
    if m.phase_margin_omega is not None and np.isfinite(m.phase_margin_deg):
        parts.append(f"PM {m.phase_margin_deg:.3g}° @ {m.phase_margin_omega * HZ:.3g} Hz")
    else:
        parts.append("PM ∞")
    return " ".join(parts)


def plot_bode(
    analysis: LoopAnalysis,
    *,
    at: LoopPoint = LoopPoint.INPUT,
    channels: Sequence[str] | None = None,
    modes: bool = True,
    wrap_phase: bool = True,
    unit: str | FrequencyUnit = FrequencyUnit.HZ,
    requirements: Sequence[RequirementBand] = (),
    ax: Sequence[Axes] | None = None,
) -> Figure:
    """Bode diagram of the loop-at-a-time loops at ``at``, margins marked as MATLAB's
    ``margin`` does: a vertical line from 0 dB to ``|L|`` at the binding phase crossing
    (GM) and from -180 deg to the phase at the binding gain crossing (PM), the values in the
    legend; every other crossing dotted; the plant modes drawn (named where the loop gain
    near them exceeds -40 dB, labels thinned so none overlaps); ``requirements`` shaded.

    Axes by :mod:`acs.plotting._layout` (frequency in ``unit``, ``"Hz"`` or ``"rad/s"``);
    the phase is wrapped into (-360, 0] unless ``wrap_phase=False``. ``ax``: two axes
    (magnitude, phase).
    """
    pa = point(analysis, at)
    u = FrequencyUnit.of(unit)
    fig, am, ap = axes_pair(ax)
    idx = channel_indices(pa, channels)
    wmin, wmax = frequency_range(analysis, pa, idx)
    w = pa.omega
    sel = (w >= wmin) & (w <= wmax)
    f = w[sel] * u.scale
    labels: list[Text] = []
    mags = []
    for j in idx:
        ch = pa.channels[j]
        lj = pa.channel_L[sel, j]
        mags.append(_db(lj))
        (line,) = am.semilogx(f, mags[-1], lw=1.0, label=_margin_legend(ch))
        colour = to_hex(line.get_color())
        ph = _phase(lj)
        ap.semilogx(f, _wrapped(ph) if wrap_phase else ph, lw=1.0, color=colour)
        labels += _mark_margins(ch, am, ap, colour, w[sel], ph, wmin, wmax, u, wrap_phase)
    ylim = magnitude_limits(mags, must_show=[b.level_db for b in requirements] + [0.0])
    _shade(am, requirements, u, ylim[1])
    am.axhline(0.0, color="k", lw=0.6)
    if wrap_phase:
        ap.set_ylim(-360.0, 0.0)
        ap.set_yticks(np.arange(-360, 1, 90))
        ap.axhline(-180.0, color="k", lw=0.6, ls="--")
    else:
        lo = float(np.nanmin(ap.get_ylim()))
        for k in range(int(np.floor(lo / 360.0)), 1):
            ap.axhline(-180.0 + 360.0 * k, color="k", lw=0.6, ls="--")
    mode_labels = (
        _mark_modes(analysis, (am, ap), wmin, wmax, u, _mode_levels(analysis, pa, idx))
        if modes
        else []
    )
    am.set_xlim(wmin * u.scale, wmax * u.scale)
    am.set_ylim(*ylim)
    am.set_ylabel("|L| (dB)")
    ap.set_ylabel("phase (deg)")
    ap.set_xlabel(u.label)
    am.set_title(f"{analysis.name}: open loop at the plant {at.value} (loop at a time)")
    am.legend(fontsize=6.5, loc="lower left")
    am.grid(True, which="both", lw=0.3)
    ap.grid(True, which="both", lw=0.3)
    declutter(fig, labels + mode_labels)
    return fig


def _mark_margins(
    ch,  # noqa: ANN001
    am: Axes,
    ap: Axes,
    colour: str,
    w: np.ndarray,
    ph: np.ndarray,
    wmin: float,
    wmax: float,
    u: FrequencyUnit,
    wrap_phase: bool,
) -> list[Text]:
    """MATLAB ``margin`` marks for one loop; returns the labels (binding ones first)."""
    m = ch.classical
    k = u.scale
    first: list[Text] = []
    rest: list[Text] = []
    for c in m.gain_crossings:
        if not wmin <= c.omega <= wmax:
            continue
        y = -np.mod(-c.phase_deg, 360.0) if wrap_phase else float(np.interp(c.omega, w, ph))
        binding = c.omega == m.phase_margin_omega
        ref = y - c.phase_margin_deg if binding else None
        am.plot(c.omega * k, 0.0, "o", ms=3.5, color=colour)
        ap.plot(c.omega * k, y, "o", ms=3.5, color=colour)
        if ref is not None:
            ap.vlines(c.omega * k, ref, y, color=colour, lw=1.6)
        t = ap.annotate(
            f"PM {c.phase_margin_deg:.3g}°",
            (c.omega * k, y),
            fontsize=6,
            color=colour,
            xytext=(4, 4),
            textcoords="offset points",
        )
        (first if binding else rest).append(t)
    bind = {m.gain_margin_omega, m.gain_reduction_omega}
    for pc in m.phase_crossings:
        if pc.omega <= 0 or not wmin <= pc.omega <= wmax:
            continue
        am.plot(pc.omega * k, pc.gain_db, "s", ms=3, mfc="none", color=colour)
        if pc.omega in bind:
            am.vlines(pc.omega * k, 0.0, pc.gain_db, color=colour, lw=1.6)
            first.append(
                am.annotate(
                    f"GM {pc.margin_db:.3g} dB",
                    (pc.omega * k, pc.gain_db),
                    fontsize=6,
                    color=colour,
                    xytext=(4, -9),
                    textcoords="offset points",
                )
            )
    return first + rest


def plot_nichols(
    analysis: LoopAnalysis,
    *,
    at: LoopPoint = LoopPoint.INPUT,
    channels: Sequence[str] | None = None,
    gain_margin_db: float = 6.0,
    phase_margin_deg: float = 30.0,
    modulus_margin: float | None = 0.5,
    gain_limits_db: tuple[float, float] | None = None,
    ax: Axes | None = None,
) -> Figure:
    """Nichols chart (phase wrapped into (-360, 0]) with the exclusion zone of the margin
    requirements: the rectangle ``|gain| < gain_margin_db``, ``|phase + 180| <
    phase_margin_deg`` around the critical point, and (if given) the contour
    ``|1 + L| = modulus_margin``, inside which the locus must not pass. The locus is drawn
    over the frequency range of :mod:`acs.plotting._layout`; ``gain_limits_db`` default:
    the magnitude range it spans."""
    pa = point(analysis, at)
    fig, a = axes(ax, figsize=(6.5, 5.5))
    idx = channel_indices(pa, channels)
    wmin, wmax = frequency_range(analysis, pa, idx)
    pos = (pa.omega >= wmin) & (pa.omega <= wmax)
    mags = [_db(pa.channel_L[pos, j]) for j in idx]
    if gain_limits_db is None:
        gain_limits_db = magnitude_limits(mags, must_show=(-gain_margin_db, gain_margin_db))
    for j in idx:
        lj = pa.channel_L[pos, j]
        a.plot(_wrapped(np.degrees(np.angle(lj))), _db(lj), lw=1.0, label=pa.channels[j].channel)
    a.add_patch(
        Rectangle(
            (-180.0 - phase_margin_deg, -gain_margin_db),
            2 * phase_margin_deg,
            2 * gain_margin_db,
            color="tab:red",
            alpha=0.15,
            lw=0,
            label=f"exclusion (GM {gain_margin_db:g} dB, PM {phase_margin_deg:g}°)",
        )
    )
    if modulus_margin is not None and 0 < modulus_margin < 1:
        z = -1.0 + modulus_margin * np.exp(1j * np.linspace(0, 2 * np.pi, 721))
        a.plot(
            -np.mod(-np.degrees(np.angle(z)), 360.0),
            _db(z),
            color="tab:red",
            lw=0.7,
            ls="--",
            label=f"|1+L| = {modulus_margin:g}",
        )
    a.plot(-180.0, 0.0, "r+", ms=10)
    a.set_xlim(-360.0, 0.0)
    a.set_xticks(np.arange(-360, 1, 45))
    a.set_ylim(*gain_limits_db)
    a.set_xlabel("phase (deg)")
    a.set_ylabel("gain (dB)")
    a.set_title(f"{analysis.name}: Nichols at the plant {at.value}")
    a.grid(True, lw=0.3)
    a.legend(fontsize=7)
    return fig


def plot_nyquist(
    analysis: LoopAnalysis,
    *,
    at: LoopPoint = LoopPoint.INPUT,
    channels: Sequence[str] | None = None,
    limit: float = 3.0,
    ax: Axes | None = None,
) -> Figure:
    """Nyquist plot around -1 of the loop-at-a-time loops: ``omega >= 0`` solid, the
    negative-frequency mirror thin dashed, each loop's modulus-margin circle (centre -1)
    dash-dotted and filled faintly, the unit circle grey; the view is ``|Re|, |Im| <=
    limit``."""
    pa = point(analysis, at)
    idx = channel_indices(pa, channels)
    curves = [(pa.channels[j].channel, pa.channel_L[:, j]) for j in idx]
    mm = [pa.channels[j].classical.modulus_margin for j in idx]
    title = f"{analysis.name}: Nyquist at the plant {at.value} (loop at a time)"
    return nyquist_figure(curves, title=title, modulus_margins=mm, limit=limit, ax=ax)


def nyquist_figure(
    curves: Sequence[tuple[str, np.ndarray]],
    *,
    title: str,
    modulus_margins: Sequence[float] | None = None,
    limit: float = 3.0,
    ax: Axes | None = None,
) -> Figure:
    """The Nyquist drawing of :func:`plot_nyquist` for given responses ``(label, L(j w))``
    on ``w >= 0`` (also for an unstable loop, whose analysis has no margins)."""
    fig, a = axes(ax, figsize=(6.4, 6.0))
    for k, (name, lj) in enumerate(curves):
        ok = np.isfinite(lj)
        (line,) = a.plot(lj[ok].real, lj[ok].imag, lw=1.1, label=f"{name} (ω ≥ 0)")
        c = line.get_color()
        a.plot(
            lj[ok].real,
            -lj[ok].imag,
            lw=0.7,
            ls=(0, (4, 3)),
            color=c,
            alpha=0.7,
            label="mirror (ω < 0)" if k == 0 else None,
        )
        if modulus_margins is not None and np.isfinite(modulus_margins[k]):
            r = modulus_margins[k]
            a.add_patch(Circle((-1.0, 0.0), r, fill=True, color=c, alpha=0.06, lw=0))
            a.add_patch(
                Circle(
                    (-1.0, 0.0),
                    r,
                    fill=False,
                    ls="-.",
                    lw=1.0,
                    color=c,
                    label=f"{name} modulus margin {r:.2f}",
                )
            )
    a.add_patch(Circle((0.0, 0.0), 1.0, fill=False, color="0.55", lw=0.7, label="|L| = 1"))
    a.plot(-1.0, 0.0, "r+", ms=11, mew=1.5, label="critical point −1")
    a.set_xlim(-limit, limit)
    a.set_ylim(-limit, limit)
    a.set_aspect("equal")
    a.set_xlabel("Re L (–)")
    a.set_ylabel("Im L (–)")
    a.set_title(title)
    a.grid(True, lw=0.3)
    a.legend(fontsize=6.5, loc="upper right")
    return fig


def plot_sensitivity(
    analysis: LoopAnalysis,
    *,
    at: LoopPoint = LoopPoint.INPUT,
    channels: Sequence[str] | None = None,
    unit: str | FrequencyUnit = FrequencyUnit.HZ,
    ax: Axes | None = None,
) -> Figure:
    """``|S|`` (solid) and ``|T|`` (dashed) per channel, and ``sigma_max`` of the MIMO ``S``
    and ``T`` (black), with the ``|S|`` peaks marked; axes by :mod:`acs.plotting._layout`."""
    pa = point(analysis, at)
    u = FrequencyUnit.of(unit)
    fig, a = axes(ax)
    idx = channel_indices(pa, channels)
    wmin, wmax = frequency_range(analysis, pa, idx)
    w = pa.omega
    sel = (w >= wmin) & (w <= wmax)
    f = w[sel] * u.scale
    curves = []
    for j in idx:
        lj = pa.channel_L[sel, j]
        ch = pa.channels[j]
        with np.errstate(divide="ignore", invalid="ignore"):
            s_db, t_db = _db(1 / (1 + lj)), _db(lj / (1 + lj))
        curves += [s_db, t_db]
        (line,) = a.semilogx(
            f,
            s_db,
            lw=1.0,
            label=f"|S| {ch.channel} (peak {20 * np.log10(ch.sensitivity_peak):.3g} dB)",
        )
        a.semilogx(f, t_db, lw=1.0, ls="--", color=line.get_color(), label=f"|T| {ch.channel}")
        a.plot(
            ch.sensitivity_peak_omega * u.scale,
            20 * np.log10(ch.sensitivity_peak),
            "v",
            color=line.get_color(),
            ms=5,
        )
    n = pa.L.shape[1]
    if n > 1:
        eye = np.eye(n)
        S = np.linalg.inv(eye[None] + pa.L[sel])
        ss = _db(np.linalg.svd(S, compute_uv=False)[:, 0])
        tt = _db(np.linalg.svd(eye[None] - S, compute_uv=False)[:, 0])
        curves += [ss, tt]
        a.semilogx(f, ss, "k", lw=1.2, label="σmax(S)")
        a.semilogx(f, tt, "k--", lw=1.2, label="σmax(T)")
    a.axhline(0.0, color="0.5", lw=0.6)
    lo, hi = magnitude_limits(curves)
    a.set_ylim(max(lo, -60.0), hi)
    a.set_xlim(wmin * u.scale, wmax * u.scale)
    a.set_xlabel(u.label)
    a.set_ylabel("gain (dB)")
    a.set_title(f"{analysis.name}: sensitivity S and complementary T, plant {at.value}")
    a.grid(True, which="both", lw=0.3)
    a.legend(fontsize=6.5, ncol=2, loc="lower right")
    return fig


def plot_singular_values(
    analysis: LoopAnalysis,
    *,
    at: LoopPoint = LoopPoint.INPUT,
    unit: str | FrequencyUnit = FrequencyUnit.HZ,
    ax: Axes | None = None,
) -> Figure:
    """Singular values of the MIMO loop ``L(j omega)`` at ``at`` (dB), plant modes drawn;
    axes by :mod:`acs.plotting._layout`."""
    pa = point(analysis, at)
    u = FrequencyUnit.of(unit)
    fig, a = axes(ax)
    idx = list(range(len(pa.channels)))
    wmin, wmax = frequency_range(analysis, pa, idx)
    sel = (pa.omega >= wmin) & (pa.omega <= wmax)
    with np.errstate(invalid="ignore"):
        sv = np.linalg.svd(np.nan_to_num(pa.L[sel], nan=0.0, posinf=1e300), compute_uv=False)
    curves = []
    for i in range(sv.shape[1]):
        curves.append(_db(sv[:, i]))
        a.semilogx(pa.omega[sel] * u.scale, curves[-1], lw=1.0, label=f"σ{i + 1}(L)")
    labels = _mark_modes(analysis, (a,), wmin, wmax, u, _mode_levels(analysis, pa, idx))
    a.axhline(0.0, color="k", lw=0.6)
    a.set_xlim(wmin * u.scale, wmax * u.scale)
    a.set_ylim(*magnitude_limits(curves))
    a.set_xlabel(u.label)
    a.set_ylabel("singular values (dB)")
    a.set_title(f"{analysis.name}: singular values of L at the plant {at.value}")
    a.grid(True, which="both", lw=0.3)
    a.legend(fontsize=7, loc="lower left")
    declutter(fig, labels)
    return fig


def plot_disk_margins(
    analysis: LoopAnalysis,
    *,
    at: LoopPoint = LoopPoint.INPUT,
    unit: str | FrequencyUnit = FrequencyUnit.HZ,
    ax: Sequence[Axes] | None = None,
) -> Figure:
    """MATLAB ``diskmarginplot``: the disk gain margin (dB) and disk phase margin (deg)
    versus frequency, loop-at-a-time per channel and multiloop (black), each minimum marked;
    from the disk size ``alpha(omega)`` and the skew (:func:`acs.analysis.disk.
    disk_gain_phase`). ``ax``: two axes (gain, phase)."""
    pa = point(analysis, at)
    u = FrequencyUnit.of(unit)
    fig, ag, ap = axes_pair(ax)
    wmin, wmax = frequency_range(analysis, pa, list(range(len(pa.channels))))
    disks: list[tuple[str, DiskMargin, str | None]] = [
        (ch.channel, ch.disk, None) for ch in pa.channels
    ]
    disks.append(("multiloop", pa.multiloop_disk, "k"))
    gm_all = []
    for name, d, colour in disks:
        sel = (d.omega_grid >= wmin) & (d.omega_grid <= wmax)
        gp = np.array([disk_gain_phase(x, d.skew) for x in d.alpha_curve[sel]])
        if not gp.size:
            continue
        with np.errstate(divide="ignore", invalid="ignore"):  # gamma_min <= 0: no lower GM
            down = np.where(gp[:, 0] > 0, -20 * np.log10(np.abs(gp[:, 0])), np.inf)
            gm = np.minimum(down, 20 * np.log10(gp[:, 1]))
        gm_all.append(gm)
        dgm = min(-d.gain_margin_db[0], d.gain_margin_db[1])
        lw = 1.4 if colour else 1.0
        (line,) = ag.semilogx(
            d.omega_grid[sel] * u.scale,
            gm,
            lw=lw,
            color=colour,
            label=f"{name}: ±{dgm:.3g} dB, ±{d.phase_margin_deg:.3g}° @ {d.omega * HZ:.3g} Hz",
        )
        ap.semilogx(d.omega_grid[sel] * u.scale, gp[:, 2], lw=lw, color=line.get_color())
        if wmin <= d.omega <= wmax:
            ag.plot(d.omega * u.scale, dgm, "o", mfc="none", color=line.get_color(), ms=6)
            ap.plot(
                d.omega * u.scale, d.phase_margin_deg, "o", mfc="none", color=line.get_color(), ms=6
            )
    top = max(10.0, min(40.0, float(np.nanmax(np.concatenate(gm_all))) if gm_all else 10.0))
    ag.set_ylim(0.0, top)
    ap.set_ylim(0.0, 90.0)
    ap.set_yticks(np.arange(0, 91, 15))
    ag.set_xlim(wmin * u.scale, wmax * u.scale)
    ag.set_ylabel("disk gain margin (dB)")
    ap.set_ylabel("disk phase margin (deg)")
    ap.set_xlabel(u.label)
    ag.set_title(
        f"{analysis.name}: disk margins at the plant {at.value} (skew {pa.multiloop_disk.skew:g})"
    )
    ag.legend(fontsize=6.5, loc="upper right")
    for x in (ag, ap):
        x.grid(True, which="both", lw=0.3)
    return fig


__all__ = [
    "RequirementBand",
    "nyquist_figure",
    "plot_bode",
    "plot_disk_margins",
    "plot_nichols",
    "plot_nyquist",
    "plot_sensitivity",
    "plot_singular_values",
]
