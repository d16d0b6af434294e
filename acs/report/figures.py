"""The figures of a design report, drawn from a :class:`acs.review.DesignReview`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure

from acs.analysis import LoopPoint
from acs.design.spec import Quantity
from acs.plotting.flight import plot_flight
from acs.plotting.frequency import (
    plot_bode,
    plot_disk_margins,
    plot_nichols,
    plot_nyquist,
    plot_sensitivity,
    plot_singular_values,
)
from acs.plotting.time import plot_margin_sweep, plot_step
from acs.review.review import DesignReview


@dataclass(frozen=True)
class ReportFigure:
    name: str  #: file stem
    title: str
    caption: str
    figure: Figure


def _limit(review: DesignReview, q: Quantity, default: float) -> float:
    lims = [r.limit for r in review.spec.requirements if r.quantity is q]
    return max(lims) if lims else default


def review_figures(review: DesignReview) -> list[ReportFigure]:
    """Every figure of the report, in report order (none for an unstable design loop but
    the flights and the step)."""
    out: list[ReportFigure] = []
    a = review.analysis
    if a.stability.stable:
        out.append(
            ReportFigure(
                "bode_input",
                "Open loop at the plant input (Bode)",
                "Loop-at-a-time l_i at the plant input, other loops closed; every 0 dB "
                "crossing marked with its phase margin, the plant's flexible modes drawn.",
                plot_bode(a, at=LoopPoint.INPUT),
            )
        )
        gm = _limit(review, Quantity.GAIN_MARGIN_DB, 6.0)
        pm = _limit(review, Quantity.PHASE_MARGIN_DEG, 30.0)
        mm = _limit(review, Quantity.MODULUS_MARGIN, 0.5)
        out.append(
            ReportFigure(
                "nichols_input",
                "Nichols chart at the plant input",
                f"Exclusion zone from the requirements: gain {gm:g} dB, phase {pm:g} deg, "
                f"modulus margin {mm:g} (contour |1 + L| = {mm:g}).",
                plot_nichols(a, gain_margin_db=gm, phase_margin_deg=pm, modulus_margin=mm),
            )
        )
        out.append(
            ReportFigure(
                "nyquist_input",
                "Nyquist diagram at the plant input",
                "Loop-at-a-time, zoomed on the critical point.",
                plot_nyquist(a),
            )
        )
        out.append(
            ReportFigure(
                "sensitivity_input",
                "Sensitivity and complementary sensitivity",
                "|S| (solid), |T| (dashed) per channel; sigma_max of the MIMO S and T.",
                plot_sensitivity(a),
            )
        )
        out.append(
            ReportFigure(
                "singular_values_input",
                "Singular values of the MIMO loop at the plant input",
                "",
                plot_singular_values(a),
            )
        )
        out.append(
            ReportFigure(
                "disk_margins_input",
                "Disk margin versus frequency",
                "Loop-at-a-time per channel and multiloop (balanced, skew 0).",
                plot_disk_margins(a),
            )
        )
        if a.output is not None:
            out.append(
                ReportFigure(
                    "bode_output",
                    "Open loop at the plant output (Bode)",
                    "Loop broken at the sensors, loop-at-a-time.",
                    plot_bode(a, at=LoopPoint.OUTPUT),
                )
            )
    if review.full is not None and review.full.stability.stable:
        out.append(
            ReportFigure(
                "bode_full_model",
                "Spillover: the controller on the full linear model (all modes)",
                "Loop-at-a-time at the plant input with every mode of every appendage kept: "
                "the modes the design truncated appear here.",
                plot_bode(review.full, at=LoopPoint.INPUT),
            )
        )
    if review.sweep is not None:
        out.append(
            ReportFigure(
                "margins_vs_hinge",
                f"Margins versus the hinge angle ({', '.join(review.sweep_hinges)})",
                "Controller fixed, plant relinearised at each angle (the array turns once per "
                "orbit); the worst case circled, unstable points crossed.",
                plot_margin_sweep(
                    review.sweep,
                    scale=180.0 / np.pi,
                    xlabel="hinge angle (deg)",
                ),
            )
        )
    if review.step is not None:
        out.append(
            ReportFigure(
                "step_linear_nonlinear",
                "Small step: linear (design plant) and nonlinear (all modes) overlaid",
                "Attitude error after a reference step, ideal torque and perfect sensors, the "
                "design's rate and delay.",
                plot_step(review.step),
            )
        )
    for f in review.flights:
        if f.result is not None:
            out.append(
                ReportFigure(
                    f"flight_{f.scenario}",
                    f"Scenario {f.scenario} on the full nonlinear model",
                    "Attitude and rate error, the largest modal coordinates, torque "
                    "(applied solid, commanded dashed), wheel momentum; saturation shaded.",
                    plot_flight(f.result),
                )
            )
    return out


__all__ = ["ReportFigure", "review_figures"]
