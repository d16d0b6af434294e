"""Plots of the analysis results (the only acs package that imports matplotlib).

Every function has the shape ``plot_x(result, *, ..., ax=None) -> Figure``: it draws a result
of :mod:`acs.analysis` (no computation beyond unit conversion) into ``ax`` or into a new
:class:`matplotlib.figure.Figure`. Figures are created without pyplot (on an Agg canvas), so
no GUI backend or global state is involved; ``fig.savefig(path)`` renders with Agg (writing
the file is the caller's business, :mod:`acs.io` in the report). Frequency axes follow the
rules of :mod:`acs.plotting._layout` (Hz by default, the loop's useful band).
"""

from acs.plotting.compare import plot_bode_overlay, plot_step_overlay
from acs.plotting.frequency import (
    RequirementBand,
    nyquist_figure,
    plot_bode,
    plot_disk_margins,
    plot_nichols,
    plot_nyquist,
    plot_sensitivity,
    plot_singular_values,
)
from acs.plotting.poles import plot_pole_map, plot_root_locus
from acs.plotting.time import plot_margin_sweep, plot_step, plot_unit_step

__all__ = [
    "RequirementBand",
    "nyquist_figure",
    "plot_bode",
    "plot_bode_overlay",
    "plot_disk_margins",
    "plot_margin_sweep",
    "plot_nichols",
    "plot_nyquist",
    "plot_pole_map",
    "plot_root_locus",
    "plot_sensitivity",
    "plot_singular_values",
    "plot_step",
    "plot_step_overlay",
    "plot_unit_step",
]
