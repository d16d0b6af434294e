"""Linear evaluation of one campaign sample: every loop requirement of the design on the
relinearised perturbed plant, the design's controller fixed.

The plant is built as ``acs check`` builds the design plant at another operating point
(:meth:`acs.design.controller_design.ControllerDesign.continuous_loop_plant_at`): the perturbed
spacecraft (:func:`acs.campaign.perturb.perturbed_spacecraft`) truncated and linearised
with the design's reference, truncation rule and hinge drives, at the sample's hinge
angles; the actuator and sensor matrices of the sample multiply its torque inputs and its
measured attitude/rate outputs; the loop is closed with the design's feedback compensator
at the sample's computational delay and star-tracker latency
(:meth:`ControllerDesign.loop_delays` otherwise). Each requirement is then
evaluated by :func:`acs.review.requirements.evaluate_loop_requirement` on the loop broken at
the plant input, at the sample's own values: ``over = "hinge_angles"`` and a flexible
requirement's ``frequency_dispersion`` are not applied on top (the campaign samples the
angle and the frequencies itself), and flexible modes are assessed at the sample's
frequencies and damping.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import control as ct
import numpy as np

from acs.analysis import (
    AnalysisSettings,
    Feedback,
    FeedbackLoop,
    LoopAnalysis,
    LoopPoint,
    ModeUncertainty,
    analyse_loop,
)
from acs.blas import single_threaded
from acs.campaign.flights import Flights
from acs.campaign.margins import campaign_analysis
from acs.campaign.perturb import (
    actuator_matrix,
    hinge_angles,
    perturbed_spacecraft,
    sensor_matrices,
)
from acs.campaign.relin import fast_linear_model
from acs.design.controller_design import ControllerDesign
from acs.design.hardware import hinge_drives
from acs.design.spec import Quantity, Requirement
from acs.design.synthesis_model import design_plant
from acs.errors import AcsInputError
from acs.model.spec import Spacecraft
from acs.model.truncated_model import linear_model
from acs.review.requirements import (
    RequirementResult,
    dispersion_of,
    evaluate_loop_requirement,
)

THETA = ("theta_x", "theta_y", "theta_z")
OMEGA = ("omega_x", "omega_y", "omega_z")
#: the flexible-mode assessment of a sample: at its own frequencies and damping.
AT_SAMPLE = ModeUncertainty(freq_uncertainty=0.0, n_freq=1, n_zeta=1, zeta_scale=(1.0, 1.0))


@dataclass(frozen=True, kw_only=True)
class Evaluator:
    """What every sample shares: the nominal spacecraft, the design, the requirements."""

    sc: Spacecraft
    design: ControllerDesign
    requirements: tuple[Requirement, ...]
    #: ``"fast"``: relinearised without casadi (:mod:`acs.campaign.relin`) and only the
    #: analysis the requirements read (:mod:`acs.campaign.margins`); ``"full"``: the
    #: general :func:`linear_model` and :func:`analyse_loop` of ``acs check``.
    analysis: str = "fast"
    #: the scenario requirements flown per sample (:mod:`acs.campaign.flights`; None: none)
    flights: Flights | None = None

    def __post_init__(self) -> None:
        if self.analysis not in ("fast", "full"):
            raise AcsInputError(f"analysis must be 'fast' or 'full', got {self.analysis!r}")

    @property
    def all_requirements(self) -> tuple[Requirement, ...]:
        """The loop requirements, then the flown ones."""
        return self.requirements + (self.flights.requirements if self.flights else ())

    @property
    def quantities(self) -> tuple[str, ...]:
        """Column names of :meth:`evaluate`'s values."""
        return tuple(r.id for r in self.all_requirements)

    def loop(self, values: Mapping[str, float]) -> FeedbackLoop:
        """The design's feedback loop on the plant of the sample ``values``.

        The perturbed spacecraft is relinearised with the design's reference, truncation
        and hinge drives at the sample's hinge angles, its torque inputs and measured
        attitude/rate scaled and rotated by the sample's actuator and sensor matrices,
        and closed with the design's feedback compensator at the sample's ``delay_s`` and
        ``star_tracker.latency_s`` (the design's loop delays otherwise).
        """
        d, spec = self.design, self.design.spec
        moved = perturbed_spacecraft(self.sc, values)
        angles = dict(spec.plant.hinge_angles)
        angles.update(hinge_angles(self.sc, values))
        kw = dict(
            reference=spec.plant.reference,
            hinge_angles=angles,
            truncation=spec.plant.truncation,
            static_correction=spec.plant.static_correction,
            name=spec.name,
        )
        if self.analysis == "fast":
            lin = fast_linear_model(moved, **kw)  # type: ignore[arg-type]
        else:
            lin, _ = linear_model(moved, **kw)  # type: ignore[arg-type]
        dp = design_plant(lin, hinge_drives=hinge_drives(spec.actuators))
        plant = _hardware(d.continuous_loop_plant(dp), values)
        delay, latency = d.loop_delays()
        delay = float(values.get("delay_s", delay))
        if "star_tracker.latency_s" in values:
            lat = float(values["star_tracker.latency_s"])
            measured = set(d.feedback_compensator.input_labels)
            latency = {n: lat for n in THETA if n in measured and lat}
        return FeedbackLoop(
            plant,
            d.feedback_compensator,
            feedback=Feedback.POSITIVE,
            delay=delay,
            sensor_delays=latency,
            mode_shares=dp.dispersion_shares(),
            name=spec.name,
        )

    def results(
        self, values: Mapping[str, float], sample: int = 0
    ) -> tuple[LoopAnalysis | None, list[RequirementResult]]:
        """The loop analysis of the sample ``values`` (None without loop requirements) and
        every requirement evaluated on it, then on the flights of ``sample`` (its noise)."""
        a, out = None, []
        if self.requirements:
            a, out = self._loop_results(values)
        if self.flights is not None:
            out += self.flights.fly(values, sample)
        return a, out

    def _loop_results(
        self, values: Mapping[str, float]
    ) -> tuple[LoopAnalysis, list[RequirementResult]]:
        loop = self.loop(values)
        flex = any(r.quantity is Quantity.FLEXIBLE_ATTENUATION_DB for r in self.requirements)
        if self.analysis == "fast":
            a = campaign_analysis(loop, self.requirements, flexible=AT_SAMPLE if flex else None)
        else:
            a = analyse_loop(
                loop,
                settings=AnalysisSettings(
                    points=(LoopPoint.INPUT,), flexible=AT_SAMPLE if flex else None
                ),
            )
        out = []
        for r in self.requirements:
            flexible = {dispersion_of(r): a.flexible} if a.flexible is not None else None
            out.append(evaluate_loop_requirement(r, a, flexible))
        return a, out

    def evaluate(
        self, values: Mapping[str, float], sample: int = 0
    ) -> dict[str, float | bool | None]:
        """``{requirement id: value, requirement id + ".passed": verdict, "stable": ...}``
        of the sample ``values`` (``None``: no value, e.g. an unstable loop); ``sample``:
        its index (the noise stream of its flights). Evaluated with one BLAS thread
        (:func:`acs.blas.single_threaded`): the small matrices gain nothing from more, the
        spinning threads of two processes would share two cores (measured: 2 workers as
        slow as one process), and the rows are then the same bits whatever the BLAS thread
        count of the process or the worker."""
        with single_threaded():
            a, results = self.results(values, sample)
        out: dict[str, float | bool | None] = {}
        if a is not None:
            out["stable"] = bool(a.stability.stable)
        for res in results:
            v = res.value
            out[res.id] = None if v is None or not np.isfinite(v) else float(v)
            out[f"{res.id}.passed"] = bool(res.passed)
        return out


def _hardware(plant: ct.StateSpace, values: Mapping[str, float]) -> ct.StateSpace:
    """``plant`` with the applied torque ``A u`` and the measured ``S_theta theta``,
    ``S_omega omega`` of the sample (unchanged when it perturbs neither)."""
    A = actuator_matrix(values)
    S_t, S_w = sensor_matrices(values)
    if (
        np.array_equal(A, np.eye(3))
        and np.array_equal(S_t, np.eye(3))
        and np.array_equal(S_w, np.eye(3))
    ):
        return plant
    B = np.asarray(plant.B, float) @ A
    C = np.asarray(plant.C, float).copy()
    D = np.asarray(plant.D, float) @ A
    labels = list(plant.output_labels)
    for names, S in ((THETA, S_t), (OMEGA, S_w)):
        rows = [labels.index(n) for n in names]
        C[rows] = S @ C[rows]
        D[rows] = S @ D[rows]
    return ct.ss(
        plant.A,
        B,
        C,
        D,
        inputs=list(plant.input_labels),
        outputs=labels,
        states=list(plant.state_labels),
        name=plant.name,
    )


def loop_requirements(
    requirements: tuple[Requirement, ...], ids: tuple[str, ...] = ()
) -> tuple[Requirement, ...]:
    """The design's loop requirements named by ``ids`` (all of them when empty), in the
    design's order."""
    loop = [r for r in requirements if r.quantity.context == "loop"]
    return tuple(r for r in loop if not ids or r.id in ids)


__all__ = ["AT_SAMPLE", "Evaluator", "loop_requirements"]
