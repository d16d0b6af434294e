"""Figure/axes plumbing shared by the plots (no pyplot: figures are backend-free)."""

from __future__ import annotations

from collections.abc import Sequence

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from acs.analysis.analyse import LoopAnalysis, LoopPointAnalysis
from acs.analysis.loop import LoopPoint
from acs.errors import AcsInputError


def new_figure(figsize: tuple[float, float]) -> Figure:
    """A constrained-layout figure on an Agg canvas (no pyplot, no GUI; text extents known)."""
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def axes(ax: Axes | None, *, figsize: tuple[float, float] = (7.0, 4.5)) -> tuple[Figure, Axes]:
    """``ax`` and its figure, or a new figure with one axes."""
    if ax is not None:
        fig = ax.get_figure()
        assert isinstance(fig, Figure)
        return fig, ax
    fig = new_figure(figsize)
    return fig, fig.add_subplot()


def axes_pair(
    ax: Sequence[Axes] | None, *, figsize: tuple[float, float] = (7.0, 6.0)
) -> tuple[Figure, Axes, Axes]:
    """Two stacked axes sharing x (magnitude, phase), or the two given."""
    if ax is not None:
        if len(ax) != 2:
            raise AcsInputError(f"this plot needs two axes (magnitude, phase), got {len(ax)}")
        fig = ax[0].get_figure()
        assert isinstance(fig, Figure)
        return fig, ax[0], ax[1]
    fig = new_figure(figsize)
    a, b = fig.subplots(2, 1, sharex=True)
    return fig, a, b


def point(analysis: LoopAnalysis, at: LoopPoint) -> LoopPointAnalysis:
    """The analysed loop point, or a clear error (e.g. the loop was unstable)."""
    try:
        return analysis.at(at)
    except ValueError as exc:
        raise AcsInputError(str(exc)) from None


def channel_indices(pa: LoopPointAnalysis, channels: Sequence[str] | None) -> list[int]:
    names = [c.channel for c in pa.channels]
    if channels is None:
        return list(range(len(names)))
    out = []
    for c in channels:
        if c not in names:
            raise AcsInputError(f"no channel {c!r} at the plant {pa.at.value}; have {names}")
        out.append(names.index(c))
    return out
