"""Linear analysis of attitude loops: margins, disk margins, flexible modes, sweeps.

Public entry points (the submodules hold the details):

* :class:`FeedbackLoop` — plant + controller (python-control ``StateSpace``, named signals);
* :func:`analyse_loop` -> :class:`LoopAnalysis` — stability, margins at the plant input and
  output per channel and multiloop, sensitivity peaks, bandwidth, flexible modes;
* :func:`classical_margins`, :func:`siso_disk_margin`, :func:`multiloop_disk_margin` on any
  frequency-response function;
* :class:`ModalResponse` — ``O(n)`` per frequency evaluation of flexible plants;
* :class:`SecondOrderResponse` — the same from the second-order form, no eigen-decomposition
  (accurate near-cancelling cross-couplings); :func:`plant_response` picks it for an acs
  linear plant whenever it applies (the default of :func:`frequency_response` on one);
* :func:`frequency_grid` / :func:`refine_grid` — grids that resolve lightly damped modes;
* :func:`margin_sweep` — margins versus a parameter (hinge angle, modal dispersion);
* :func:`step_response` — linear closed-loop step responses.

The numerical core: no matplotlib, no file access (plots: :mod:`acs.plotting`).
"""

from acs.analysis.analyse import (
    AnalysisSettings,
    ChannelAnalysis,
    LoopAnalysis,
    LoopPointAnalysis,
    analyse_loop,
)
from acs.analysis.disk import DiskMargin, disk_gain_phase, multiloop_disk_margin, siso_disk_margin
from acs.analysis.flexible import (
    ModeCase,
    ModeStabilisation,
    ModeUncertainty,
    Stabilisation,
    flexible_modes,
    mode_stabilisation,
)
from acs.analysis.freqresp import ModalResponse, PlantMode, frequency_response
from acs.analysis.freqresp_so import SecondOrderResponse, plant_response
from acs.analysis.grid import GridSpec, frequency_grid, refine_grid
from acs.analysis.loop import Feedback, FeedbackLoop, LoopPoint, Stability, loop_at_a_time
from acs.analysis.margins import ClassicalMargins, GainCrossing, PhaseCrossing, classical_margins
from acs.analysis.sweep import SweepPoint, SweepResult, WorstCase, dispersed, margin_sweep
from acs.analysis.time import StepComparison, TimeResponse, step_response, time_response

__all__ = [
    "AnalysisSettings",
    "ChannelAnalysis",
    "ClassicalMargins",
    "DiskMargin",
    "Feedback",
    "FeedbackLoop",
    "GainCrossing",
    "GridSpec",
    "LoopAnalysis",
    "LoopPoint",
    "LoopPointAnalysis",
    "ModalResponse",
    "ModeCase",
    "ModeStabilisation",
    "ModeUncertainty",
    "PhaseCrossing",
    "PlantMode",
    "SecondOrderResponse",
    "Stabilisation",
    "Stability",
    "StepComparison",
    "SweepPoint",
    "SweepResult",
    "TimeResponse",
    "WorstCase",
    "analyse_loop",
    "classical_margins",
    "disk_gain_phase",
    "dispersed",
    "flexible_modes",
    "frequency_grid",
    "frequency_response",
    "plant_response",
    "loop_at_a_time",
    "margin_sweep",
    "mode_stabilisation",
    "multiloop_disk_margin",
    "refine_grid",
    "siso_disk_margin",
    "step_response",
    "time_response",
]
