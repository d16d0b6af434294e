"""The acceptance rules every figure obeys (issue 13), as checks the figure tests share."""

from __future__ import annotations

import re

import numpy as np
from matplotlib.figure import Figure

from acs.analysis.analyse import LoopAnalysis, LoopPointAnalysis
from acs.plotting._layout import ABOVE_LAST_MODE, MAG_CLIP_DB, overlapping

UNIT = re.compile(r"\((.+)\)")


def check_readable(fig: Figure) -> None:
    """A title, labelled axes with a unit in parentheses, a legend; no two texts overlap."""
    fig.canvas.get_renderer()  # an Agg canvas: text extents are known
    titled = [a for a in fig.axes if a.get_title() or (fig._suptitle and fig._suptitle.get_text())]  # noqa: SLF001
    plots = [a for a in fig.axes if a.get_label() != "<colorbar>"]
    assert titled, "figure without a title"
    for a in plots:
        for lab in (a.get_ylabel(), a.get_xlabel() if a.get_xlabel() or _bottom(a) else "(x)"):
            assert lab and UNIT.search(lab), f"axis label without a unit: {lab!r}"
    assert any(a.get_legend() is not None for a in plots), "figure without a legend"
    assert overlapping(fig) == [], overlapping(fig)


def _bottom(a) -> bool:  # noqa: ANN001
    """The bottom axes of a shared-x column carry the x label."""
    ss = a.get_subplotspec()
    return ss is None or ss.is_last_row()


def check_frequency_axis(
    fig: Figure, analysis: LoopAnalysis, pa: LoopPointAnalysis, *, scale: float
) -> None:
    """x limits by the stated rule: from a decade below the lowest 0 dB crossing (or the grid
    start) to 1.25 x the highest kept mode or Nyquist, whichever is lower (or the grid end),
    in the axis unit (``scale``: unit per rad/s)."""
    w = pa.omega[pa.omega > 0]
    xs = [c.omega for ch in pa.channels for c in ch.classical.gain_crossings if c.omega > 0]
    lo = max(0.1 * min(xs), w[0]) if xs else w[0]
    nyq = np.pi / analysis.dt if analysis.dt else np.inf
    modes = [m.omega for m in analysis.plant_modes if m.physical]
    hi = min(ABOVE_LAST_MODE * max(modes), nyq) if modes else min(nyq, w[-1])
    hi = min(hi, w[-1])
    if hi <= 3 * lo:
        hi = min(w[-1], 10 * lo)
    x0, x1 = fig.axes[0].get_xlim()
    # rtol 1e-9: the limits are these products, set once, no arithmetic in between
    np.testing.assert_allclose([x0, x1], [lo * scale, hi * scale], rtol=1e-9)


def check_magnitude_axis(ax) -> None:  # noqa: ANN001
    lo, hi = ax.get_ylim()
    assert -MAG_CLIP_DB <= lo < 0.0 < hi <= MAG_CLIP_DB, (lo, hi)
