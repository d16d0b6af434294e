"""The figures of a design report, drawn from a :class:`acs.review.review.DesignReview`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure

from acs.analysis import LoopPoint
from acs.analysis.locus import open_loop_response, pole_map, root_locus
from acs.analysis.time import unit_step
from acs.design.spec import Quantity
from acs.plotting.flight import plot_flight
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
from acs.plotting.time import plot_margin_sweep, plot_unit_step
from acs.report.tables import SWEEP_LIMITS
from acs.review.requirements import dispersion_of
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


def requirement_bands(review: DesignReview) -> list[RequirementBand]:
    """Gain-stabilisation requirements as Bode bands: for each flexible attenuation
    requirement, over each assessed (not aliased) mode's dispersion band
    ``omega (1 +- d)``, ``|L|`` must stay below ``-limit`` dB."""
    out = []
    for r in review.spec.requirements:
        if r.quantity is not Quantity.FLEXIBLE_ATTENUATION_DB:
            continue
        d = dispersion_of(r)
        for m in review.flexible.get(d, ()):
            if m.mode.aliased or m.kind.value != "gain":
                continue
            out.append(
                RequirementBand(
                    omega_lo=m.mode.omega * (1 - d),
                    omega_hi=m.mode.omega * (1 + d),
                    level_db=-r.limit,
                    label=f"{r.id}: |L| < {-r.limit:g} dB over ±{100 * d:g} % of each mode",
                )
            )
    return out


def sweep_requirements(review: DesignReview) -> dict[str, float]:
    """Loop requirements' lower limits by sweep summary key (worst loop at the input)."""
    limits: dict[str, float] = {}
    for r in review.spec.requirements:
        if r.quantity.context == "loop" and "mimo" not in r.loops:
            limits[r.quantity.key] = max(r.limit, limits.get(r.quantity.key, -np.inf))
    return {k: limits[q] for k, q in SWEEP_LIMITS.items() if q in limits}


def _fig(name: str, title: str, caption: str, figure: Figure) -> ReportFigure:
    return ReportFigure(name=name, title=title, caption=caption, figure=figure)


def _stable_loop_figures(review: DesignReview) -> list[ReportFigure]:
    a = review.analysis
    gm = _limit(review, Quantity.GAIN_MARGIN_DB, 6.0)
    pm = _limit(review, Quantity.PHASE_MARGIN_DEG, 30.0)
    mm = _limit(review, Quantity.MODULUS_MARGIN, 0.5)
    bands = requirement_bands(review)
    out = [
        _fig(
            "bode_input",
            "Open loop at the plant input (Bode)",
            "Loop-at-a-time l_i at the plant input, other loops closed; the binding gain and "
            "phase margins drawn as MATLAB's margin does (values in the legend), every 0 dB "
            "crossing marked, the plant's flexible modes drawn (aliased ones at their folded "
            "frequency, dash-dotted)"
            + (
                ", the gain-stabilisation requirement shaded over each mode's dispersion band"
                if bands
                else ""
            )
            + ".",
            plot_bode(a, at=LoopPoint.INPUT, requirements=bands),
        ),
        _fig(
            "nichols_input",
            "Nichols chart at the plant input",
            f"Exclusion zone from the requirements: gain {gm:g} dB, phase {pm:g} deg, "
            f"modulus margin {mm:g} (contour |1 + L| = {mm:g}).",
            plot_nichols(a, gain_margin_db=gm, phase_margin_deg=pm, modulus_margin=mm),
        ),
        _fig(
            "nyquist_input",
            "Nyquist diagram at the plant input",
            "Loop-at-a-time, zoomed on the critical point: positive frequencies solid, their "
            "mirror dashed, each loop's modulus-margin circle dash-dotted.",
            plot_nyquist(a),
        ),
        _fig(
            "sensitivity_input",
            "Sensitivity and complementary sensitivity",
            "|S| (solid), |T| (dashed) per channel; sigma_max of the MIMO S and T.",
            plot_sensitivity(a),
        ),
        _fig(
            "singular_values_input",
            "Singular values of the MIMO loop at the plant input",
            "Singular values of L at the plant input; plant modes dotted.",
            plot_singular_values(a),
        ),
        _fig(
            "disk_margins_input",
            "Disk margins versus frequency",
            "As MATLAB's diskmarginplot: disk gain and phase margins per frequency, "
            "loop-at-a-time per channel and multiloop (balanced, skew 0); minima circled.",
            plot_disk_margins(a),
        ),
    ]
    if a.output is not None:
        out.append(
            _fig(
                "bode_output",
                "Open loop at the plant output (Bode)",
                "Loop broken at the sensors, loop-at-a-time.",
                plot_bode(a, at=LoopPoint.OUTPUT),
            )
        )
    return out


def _pole_figures(review: DesignReview) -> list[ReportFigure]:
    """Pole map and root locus (any design), and for an unstable one the Nyquist curves that
    show the encirclement."""
    loop = review.loop
    out = [
        _fig(
            "poles",
            "Closed-loop poles (design plant)",
            "Continuous-time equivalents of the closed-loop poles; poles of a plant mode "
            "named, aliased modes (above Nyquist) marked, unstable poles red.",
            plot_pole_map(pole_map(loop)),
        ),
        _fig(
            "root_locus",
            "Root locus versus a gain on the controller",
            "Closed-loop poles with the controller scaled by k from 0.1 to 10 (k = 1 the "
            "design); the stable range of k is in the title.",
            plot_root_locus(root_locus(loop, np.geomspace(0.1, 10.0, 41))),
        ),
    ]
    if not review.analysis.stability.stable:
        r = open_loop_response(loop, LoopPoint.INPUT)
        curves = [(c, r.channel_L[:, j]) for j, c in enumerate(r.channels)]
        curves.append(("det(I + L) − 1", r.det_minus_one))
        out.append(
            _fig(
                "nyquist_unstable",
                "Nyquist diagram at the plant input (unstable loop)",
                "Loop-at-a-time l_i and the generalised Nyquist curve det(I + L) − 1: its "
                "encirclements of −1 count the closed loop's unstable poles (with the open "
                "loop's).",
                nyquist_figure(
                    curves,
                    title=f"{review.spec.name}: Nyquist at the plant input — the loop is unstable",
                    limit=3.0,
                ),
            )
        )
    return out


def review_figures(review: DesignReview) -> list[ReportFigure]:
    """Every figure of the report, in report order. An unstable design loop gets its pole
    map, root locus and Nyquist diagram (no margins), and the flights."""
    out: list[ReportFigure] = []
    a = review.analysis
    if a.stability.stable:
        out += _stable_loop_figures(review)
    out += _pole_figures(review)
    if review.full is not None and review.full.stability.stable:
        out.append(
            _fig(
                "bode_full_model",
                "Spillover: the controller on the full linear model (all modes)",
                "Loop-at-a-time at the plant input with every mode of every appendage "
                "kept: the modes the design truncated appear here.",
                plot_bode(review.full, at=LoopPoint.INPUT),
            )
        )
    if review.sweep is not None:
        hinges = ", ".join(review.sweep_hinges)
        out.append(
            _fig(
                "margins_vs_hinge",
                f"Margins versus the hinge angle ({hinges})",
                "Controller fixed, plant relinearised at each angle (the array turns "
                "once per orbit); the worst case circled, unstable points crossed, "
                "loop requirements dashed red.",
                plot_margin_sweep(
                    review.sweep,
                    scale=180.0 / np.pi,
                    xlabel=f"hinge angle of {hinges} (deg)",
                    requirements=sweep_requirements(review),
                    title=f"{review.spec.name}: margins at the plant input versus the hinge angle",
                ),
            )
        )
    if review.step is not None:
        e0 = review.step.responses[0].y[0]  # the linear response starts at the step's error
        units = [unit_step(r, e0) for r in review.step.responses]
        out.append(
            _fig(
                "step_linear_nonlinear",
                "Unit step: linear (design plant) and nonlinear (all modes)",
                "Attitude after a small reference step, normalised per axis (0 before, "
                "1 at the target), ideal torque and perfect sensors, the design's rate "
                "and delay; stepinfo (10-90 % rise, 2 % settling, overshoot) of the "
                "nonlinear response in the legend."
                + (
                    " The nonlinear response was not flown (acs report --no-fly)."
                    if len(review.step.responses) == 1
                    else ""
                ),
                plot_unit_step(
                    units,
                    title=f"{review.spec.name}: unit attitude step "
                    "(linear dashed, nonlinear solid)",
                ),
            )
        )
    for f in review.flights:
        if f.result is not None:
            out.append(
                _fig(
                    f"flight_{f.scenario}",
                    f"Scenario {f.scenario} on the full nonlinear model",
                    "Attitude and rate error, the largest modal coordinates, torque "
                    "(applied solid, commanded dashed), wheel momentum; saturation "
                    "shaded; a manoeuvre's stepinfo in the title.",
                    plot_flight(f.result),
                )
            )
    return out


__all__ = ["ReportFigure", "requirement_bands", "review_figures", "sweep_requirements"]
