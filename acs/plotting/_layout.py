"""Axis rules shared by the frequency plots: units, the frequency range that matters, the
magnitude range that matters, and text labels that never overlap.

Frequency range (:func:`frequency_range`): from a decade below the lowest 0 dB crossing of
the drawn loops to a quarter above the highest kept plant mode or to the Nyquist frequency,
whichever is lower (a continuous loop without modes: a decade above the highest crossing).
Magnitude range (:func:`magnitude_limits`): what the curves span inside that frequency range,
padded, never beyond ``+-MAG_CLIP_DB``, always showing 0 dB.
"""

from __future__ import annotations

import enum
from collections.abc import Iterable, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.text import Annotation, Text
from matplotlib.ticker import ScalarFormatter
from matplotlib.transforms import Bbox

from acs.analysis.analyse import LoopAnalysis, LoopPointAnalysis
from acs.errors import AcsInputError

#: Magnitude axes never extend beyond this (dB): 80 dB is a factor 1e4, past any decision.
MAG_CLIP_DB = 80.0
#: Above the highest kept mode, relative.
ABOVE_LAST_MODE = 1.25


class FrequencyUnit(enum.Enum):
    """Unit of a frequency axis: ``"Hz"`` (the tables' unit, default) or ``"rad/s"``."""

    HZ = "Hz"
    RAD_S = "rad/s"

    @classmethod
    def of(cls, unit: str | FrequencyUnit) -> FrequencyUnit:
        if isinstance(unit, FrequencyUnit):
            return unit
        for u in cls:
            if u.value == unit:
                return u
        raise AcsInputError(f"frequency unit must be 'Hz' or 'rad/s', got {unit!r}")

    @property
    def scale(self) -> float:
        """Multiply rad/s by this to get the unit."""
        return 1.0 / (2.0 * np.pi) if self is FrequencyUnit.HZ else 1.0

    @property
    def label(self) -> str:
        return f"frequency ({self.value})"


def crossings(pa: LoopPointAnalysis, idx: Sequence[int]) -> list[float]:
    """Every 0 dB crossing (rad/s) of the channels ``idx``."""
    return [c.omega for j in idx for c in pa.channels[j].classical.gain_crossings if c.omega > 0]


def frequency_range(
    analysis: LoopAnalysis, pa: LoopPointAnalysis, idx: Sequence[int]
) -> tuple[float, float]:
    """``(wmin, wmax)`` rad/s by the module's rule, inside the analysed grid."""
    w = pa.omega[pa.omega > 0]
    xs = crossings(pa, idx)
    nyquist = np.pi / analysis.dt if analysis.dt else np.inf
    lo = 0.1 * min(xs) if xs else float(w[0])
    modes = [m.omega for m in analysis.plant_modes if m.physical]
    if modes:
        hi = min(ABOVE_LAST_MODE * max(modes), nyquist)
    elif np.isfinite(nyquist):
        hi = nyquist
    else:
        hi = 10.0 * max(xs) if xs else float(w[-1])
    lo, hi = max(lo, float(w[0])), min(hi, float(w[-1]))
    if hi <= 3.0 * lo:  # a degenerate loop: keep at least half a decade
        hi = min(float(w[-1]), 10.0 * lo)
    return lo, hi


def magnitude_limits(
    curves_db: Iterable[np.ndarray], *, must_show: Iterable[float] = (0.0,), pad_db: float = 5.0
) -> tuple[float, float]:
    """y limits (dB) spanning the finite values of ``curves_db`` (already restricted to the
    frequency range) and ``must_show``, padded, clipped to ``+-MAG_CLIP_DB``."""
    vals = [np.asarray(c, float).ravel() for c in curves_db]
    v = np.concatenate([x[np.isfinite(x)] for x in vals] + [np.asarray(list(must_show), float)])
    lo = max(float(np.min(v)) - pad_db, -MAG_CLIP_DB)
    hi = min(float(np.max(v)) + pad_db, MAG_CLIP_DB)
    step = 10.0
    return float(np.floor(lo / step) * step), float(np.ceil(hi / step) * step)


def plain_numbers(ax: Axes) -> None:
    """No offset or scientific notation on the y axis (3.5e-5 deg of variation is drawn on
    the absolute scale, not as a full-scale V)."""
    f = ScalarFormatter(useOffset=False)
    f.set_scientific(False)
    ax.yaxis.set_major_formatter(f)


def renderer_of(fig: Figure):  # noqa: ANN201
    """An Agg renderer of ``fig``, its layout done (an Agg canvas is attached if it has none
    that renders: figures here are made without pyplot)."""
    if not hasattr(fig.canvas, "get_renderer"):
        FigureCanvasAgg(fig)
    fig.draw_without_rendering()
    return fig.canvas.get_renderer()


def _box(t: Text, renderer, pad: float = 1.0) -> Bbox:  # noqa: ANN001
    return t.get_window_extent(renderer).expanded(1.0 + pad / 100.0, 1.0 + pad / 100.0)


def fixed_texts(fig: Figure) -> list[Text]:
    """Titles, axis labels and legend texts of ``fig`` (what labels must not cover)."""
    out: list[Text] = []
    for a in fig.axes:
        out += [a.title, a.xaxis.label, a.yaxis.label]
        out += [getattr(a, k) for k in ("_left_title", "_right_title") if hasattr(a, k)]
        leg = a.get_legend()
        if leg is not None:
            out += list(leg.get_texts())
    sup = getattr(fig, "_suptitle", None)
    if sup is not None:
        out.append(sup)
    return [t for t in out if t.get_visible() and t.get_text()]


#: Offsets (points) tried, in order, to move a label off a neighbour before hiding it.
NUDGES = ((0, 0), (0, 10), (0, -10), (12, 0), (-12, 0), (0, 20), (0, -20))


def declutter(fig: Figure, labels: Sequence[Text]) -> int:
    """Place ``labels`` (annotations, in priority order: the first wins) so that none
    overlaps another, a title, an axis label or a legend entry: each is nudged through
    :data:`NUDGES`, else hidden. Returns how many were hidden."""
    renderer = renderer_of(fig)
    placed = [_box(t, renderer) for t in fixed_texts(fig)]
    hidden = 0
    for t in labels:
        if not t.get_visible():
            continue
        base = t.xyann if isinstance(t, Annotation) else None
        ok = False
        for dx, dy in NUDGES if base is not None else ((0, 0),):
            if isinstance(t, Annotation) and base is not None:
                t.xyann = (base[0] + dx, base[1] + dy)
            b = _box(t, renderer)
            if not any(b.overlaps(p) for p in placed) and _inside(t, b, renderer):
                ok = True
                break
        if ok:
            placed.append(b)
        else:
            if isinstance(t, Annotation) and base is not None:
                t.xyann = base
            t.set_visible(False)
            hidden += 1
    return hidden


def _inside(t: Text, b: Bbox, renderer) -> bool:  # noqa: ANN001
    """The label lies within its axes (a label pushed outside would hit the tick labels)."""
    ax = t.axes
    if ax is None:
        return True
    return bool(ax.get_window_extent(renderer).expanded(1.01, 1.01).contains(b.x0, b.y0)) and bool(
        ax.get_window_extent(renderer).expanded(1.01, 1.01).contains(b.x1, b.y1)
    )


def overlapping(fig: Figure) -> list[tuple[str, str]]:
    """Pairs of visible texts of ``fig`` (annotations, titles, axis labels, legend entries)
    whose rendered boxes overlap (what the figure tests check is empty)."""
    renderer = renderer_of(fig)
    texts = fixed_texts(fig)
    for a in fig.axes:
        texts += [t for t in a.texts if t.get_visible() and t.get_text()]
    boxes = [t.get_window_extent(renderer) for t in texts]
    out = []
    for i in range(len(texts)):
        for j in range(i + 1, len(texts)):
            if boxes[i].overlaps(boxes[j]) and boxes[i].width > 0 and boxes[j].width > 0:
                out.append((texts[i].get_text(), texts[j].get_text()))
    return out


__all__ = [
    "FrequencyUnit",
    "declutter",
    "fixed_texts",
    "frequency_range",
    "magnitude_limits",
    "overlapping",
    "plain_numbers",
]
