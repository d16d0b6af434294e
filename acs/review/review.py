"""One call from a design to everything a design review asks for.

:func:`review_design` designs the controller of a :class:`~acs.design.spec.DesignSpec`, then

1. analyses the loop on the **design plant** (the truncated linear model the controller was
   designed on, sampled and delayed as designed; loop broken at the plant input and output,
   :func:`acs.analysis.analyse_loop`) with the flexible-mode assessment at every frequency
   dispersion the requirements name;
2. analyses the same controller on the **full linear model** (every mode of every
   appendage kept; loop broken at the plant input): the spillover check — its closed loop
   must be stable;
3. sweeps the margins at the plant input over the hinge angle, every hinged appendage at
   the same angle (the arrays turn once per orbit; every 45 deg by default) and over a grid of modal
   frequency/damping dispersions (all cantilever frequencies x0.8..1.2, damping x1 and
   x0.5), controller fixed, worst cases named;
4. compares the linear and the nonlinear response to a small attitude step (ideal torque,
   perfect sensors, the design's rate and delay);
5. flies every verification scenario of the design on the full nonlinear model, with the
   design's hardware;
6. evaluates every requirement (:mod:`acs.review.requirements`).

Pure computation: scenarios come in as objects (the CLI reads them), nothing is written.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from acs.analysis import (
    AnalysisSettings,
    Feedback,
    FeedbackLoop,
    LoopAnalysis,
    LoopPoint,
    ModeStabilisation,
    ModeUncertainty,
    StepComparison,
    SweepResult,
    analyse_loop,
    dispersed,
    flexible_modes,
    margin_sweep,
    time_response,
)
from acs.analysis.results import Result
from acs.blas import single_threaded
from acs.design.controller_design import ControllerDesign, design
from acs.design.spec import DesignSpec, Quantity
from acs.errors import AcsInputError
from acs.forked import fork_call
from acs.hardware.actuators import ActuatorSet, IdealTorque
from acs.model.attitude import IDENTITY, from_rotvec
from acs.model.spec import Spacecraft
from acs.review.requirements import (
    DEFAULT_DISPERSION,
    RequirementResult,
    dispersion_of,
    evaluate_loop_requirement,
    evaluate_scenario_requirement,
)
from acs.verify.precedence import flight_hardware
from acs.verify.reference import HoldReference
from acs.verify.result import SimulationResult
from acs.verify.scenario import InitialConditions, Scenario
from acs.verify.simulator import SimulationFailure, simulate_closed_loop

Progress = Callable[[str, float], None]

THETA = ("theta_x", "theta_y", "theta_z")
STEP_AXIS = np.array([1.0, 0.5, -0.3]) / np.linalg.norm([1.0, 0.5, -0.3])


@dataclass(frozen=True, kw_only=True)
class ReviewSettings:
    """What :func:`review_design` computes.

    Attributes
    ----------
    full_model : analyse the controller on the untruncated linear model too.
    hinge_sweep : sweep the hinge angle for the report (it is computed anyway when a
        requirement has ``over = "hinge_angles"``).
    hinge_sweep_deg : hinge angles of the sweep (deg, every hinge at once).
    dispersion_sweep : ``(freq_scale, zeta_scale)`` points of the modal-dispersion sweep
        (every appendage's cantilever frequencies and damping scaled together; empty: none).
    step_deg : amplitude of the linear/nonlinear step comparison (0: none).
    step_duration_s : its length.
    fly : fly the design's verification scenarios, and the nonlinear half of the step
        comparison (without it the step is the linear response alone: the nonlinear model
        with every mode is a flight, the dearest stage of a large model's review).
    """

    full_model: bool = True
    hinge_sweep: bool = True
    hinge_sweep_deg: tuple[float, ...] = tuple(float(a) for a in range(-180, 180, 45))
    dispersion_sweep: tuple[tuple[float, float], ...] = tuple(
        (f, z) for f in (0.8, 0.9, 1.1, 1.2) for z in (1.0, 0.5)
    )
    step_deg: float = 0.1
    step_duration_s: float = 60.0
    fly: bool = True


@dataclass(frozen=True, kw_only=True)
class Flight:
    """One verification scenario flown (``result`` is None when the simulation failed)."""

    scenario: str
    result: SimulationResult | None
    failure: str = ""
    wall_s: float = 0.0


@dataclass(frozen=True, kw_only=True)
class StabilityCheck(Result):
    """A built-in check: the closed loop on one plant is stable."""

    id: str
    plant: str
    passed: bool
    message: str


@dataclass(frozen=True, kw_only=True)
class DesignReview:
    """Everything :func:`review_design` found (see the module docstring)."""

    spec: DesignSpec
    design: ControllerDesign
    loop: FeedbackLoop
    analysis: LoopAnalysis
    flexible: Mapping[float, tuple[ModeStabilisation, ...]]
    full: LoopAnalysis | None
    sweep: SweepResult | None
    sweep_hinges: tuple[str, ...]
    dispersion: SweepResult | None
    step: StepComparison | None
    flights: tuple[Flight, ...]
    requirements: tuple[RequirementResult, ...]
    checks: tuple[StabilityCheck, ...]
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return all(r.passed for r in self.requirements) and all(c.passed for c in self.checks)

    def __repr__(self) -> str:
        """The verdict and one line per requirement and check (the objects inside are
        attributes: ``analysis``, ``flights``, ...)."""
        n_fail = sum(not r.passed for r in self.requirements) + sum(
            not c.passed for c in self.checks
        )
        lines = [
            f"DesignReview {self.spec.name!r}: {'PASS' if self.passed else 'FAIL'} "
            f"({len(self.requirements)} requirements, {len(self.checks)} checks, "
            f"{n_fail} failed, {len(self.flights)} flights)"
        ]
        lines += [f"  [{'PASS' if r.passed else 'FAIL'}] {r.message}" for r in self.requirements]
        lines += [f"  [{'PASS' if c.passed else 'FAIL'}] {c.message}" for c in self.checks]
        return "\n".join(lines)

    def margins(self) -> dict[str, float]:
        """Flat margins of the design-plant loop, every one "larger is better": per loop point
        and channel (``input.T_x.phase_margin_deg``...), multiloop (``input.mimo.disk_margin``),
        inputs and outputs at once (``io.mimo.disk_margin``)
        and per flexible mode (``flexible.antenna_q1.attenuation_db``, at the default
        dispersion). Empty for an unstable loop."""
        a = self.analysis
        out: dict[str, float] = {}
        for pa in (a.input, a.output):
            if pa is None:
                continue
            p = pa.at.value
            for c in pa.channels:
                cl = c.classical
                k = f"{p}.{c.channel}"
                out[f"{k}.gain_margin_db"] = cl.gain_margin_db
                out[f"{k}.gain_reduction_margin_db"] = -cl.gain_reduction_margin_db
                out[f"{k}.phase_margin_deg"] = abs(cl.phase_margin_deg)
                out[f"{k}.delay_margin_s"] = cl.delay_margin
                out[f"{k}.modulus_margin"] = cl.modulus_margin
                out[f"{k}.disk_margin"] = c.disk.alpha
            out[f"{p}.mimo.disk_margin"] = pa.multiloop_disk.alpha
            out[f"{p}.mimo.modulus_margin"] = 1.0 / pa.sensitivity_peak
        if a.io_disk is not None:  # every plant input and output perturbed at once
            out["io.mimo.disk_margin"] = a.io_disk.alpha
        modes = self.flexible.get(DEFAULT_DISPERSION) or next(iter(self.flexible.values()), ())
        seen: dict[str, int] = {}
        for m in modes:
            # two modes dominated by the same state get distinct keys (name, name#2, ...)
            seen[m.mode.name] = seen.get(m.mode.name, 0) + 1
            name = m.mode.name + (f"#{seen[m.mode.name]}" if seen[m.mode.name] > 1 else "")
            if m.kind.value == "gain":
                out[f"flexible.{name}.attenuation_db"] = m.attenuation_db
            elif m.worst_phase_margin_deg is not None:
                out[f"flexible.{name}.phase_margin_deg"] = m.worst_phase_margin_deg
        return out


def design_loop(
    d: ControllerDesign,
    plant=None,  # noqa: ANN001
    shares: tuple[tuple[float, float, float], ...] = (),
) -> FeedbackLoop:
    """The design's loop on a continuous loop plant (:meth:`ControllerDesign.
    continuous_loop_plant`, the design plant when ``plant`` is None, then with its modal
    dispersion shares): sampled by the loop with the design's computational delay and
    sensor latency (:meth:`ControllerDesign.loop_delays`), physical modes kept.

    ``shares``: the Rayleigh shares of ``plant``'s modes (:meth:`DesignPlant.
    dispersion_shares`) for the flexible-mode dispersion; empty: dispersion not known."""
    if plant is None:
        plant, shares = d.continuous_loop_plant(), d.plant.dispersion_shares()
    delay, latency = d.loop_delays()
    return FeedbackLoop(
        plant,
        d.feedback_compensator,
        feedback=Feedback.POSITIVE,
        delay=delay,
        sensor_delays=latency,
        mode_shares=shares,
        name=d.spec.name,
    )


def _analyse(loop: FeedbackLoop, *, settings: AnalysisSettings) -> LoopAnalysis:
    """:func:`analyse_loop` with one BLAS thread (:func:`acs.blas.single_threaded`: its
    small-matrix work never splits, the idle threads would only spin on the other core).
    The loop's plant is built outside, with the library's threads."""
    with single_threaded():
        return analyse_loop(loop, settings=settings)


def _analyse_nominal(loop: FeedbackLoop, dispersion: float) -> LoopAnalysis:
    return _analyse(
        loop, settings=AnalysisSettings(flexible=ModeUncertainty(freq_uncertainty=dispersion))
    )


def analyse_design(d: ControllerDesign) -> LoopAnalysis:
    """The design's nominal loop analysis, as the review computes it: the loop of
    :func:`design_loop` on the truncated continuous design plant, margins at the plant input
    and output, flexible modes under the first dispersion of the design's requirements
    (+-20 % when none says otherwise)."""
    return _analyse_nominal(design_loop(d), _dispersions(d.spec)[0])


def _dispersions(spec: DesignSpec) -> list[float]:
    ds = [
        dispersion_of(r)
        for r in spec.requirements
        if r.quantity is Quantity.FLEXIBLE_ATTENUATION_DB
    ]
    out = [DEFAULT_DISPERSION] + [d for d in ds if d != DEFAULT_DISPERSION]
    return list(dict.fromkeys(out))


def _stability(id_: str, plant: str, a: LoopAnalysis) -> StabilityCheck:
    s = a.stability
    if s.stable:
        msg = f"closed loop on the {plant} stable (largest |z| {np.max(np.abs(s.poles)):.6f})"
    else:
        msg = a.message or f"closed loop on the {plant} unstable"
    return StabilityCheck(id=id_, plant=plant, passed=s.stable, message=msg)


def _step(
    d: ControllerDesign,
    sc: Spacecraft,
    loop: FeedbackLoop,
    plant_states: list[str],
    s: ReviewSettings,
) -> StepComparison:
    """Linear (design plant) vs nonlinear (all modes) response to a small attitude step;
    the linear one alone when ``s.fly`` is false."""
    step = math.radians(s.step_deg) * STEP_AXIS
    cl = loop.closed_loop()
    A, C = np.asarray(cl.A), np.asarray(cl.C)
    x = np.zeros(A.shape[0])
    for i, name in enumerate(THETA):
        x[plant_states.index(name)] = -step[i]  # a reference step = an initial error
    n = int(round(s.step_duration_s / d.dt))
    sensors = list(loop.sensors)
    C_theta = C[[sensors.index(t) for t in THETA]]
    y = np.zeros((n + 1, 3))
    for k in range(n + 1):
        y[k] = C_theta @ x
        x = A @ x
    t = np.arange(n + 1) * d.dt
    deg = 180.0 / math.pi
    linear = time_response(t, y * deg, names=THETA, label="linear, design plant")
    if not s.fly:
        return StepComparison(
            title=f"{d.spec.name}: {s.step_deg:g} deg attitude step (deg), linear only "
            "(nonlinear not flown)",
            responses=(linear,),
        )
    scn = Scenario(
        name="step",
        duration=n * d.dt,
        reference=HoldReference(q=from_rotvec(step)),
        initial=InitialConditions(quaternion=IDENTITY.copy()),
    )
    # ideal body torque, but the design's hinge drives (the linear plant closes them too)
    acts = d.spec.actuators
    acts = None if acts is None else ActuatorSet(torque=IdealTorque(), drives=acts.drives)
    res = simulate_closed_loop(sc, scn, d.new_controller(), actuators=acts, delay=d.spec.delay)
    yn = np.column_stack([res.column(k) for k in THETA]) * deg
    m = min(len(t), len(res.t))
    nonlinear = time_response(res.t[:m], yn[:m], names=THETA, label="nonlinear, all modes")
    return StepComparison(
        title=f"{d.spec.name}: {s.step_deg:g} deg attitude step (deg), ideal torque",
        responses=(linear, nonlinear),
    )


def fly(
    designed: ControllerDesign,
    sc: Spacecraft,
    scenario: Scenario,
    *,
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Fly ``scenario`` with a fresh controller of ``designed`` (``design(spec, sc)``, computed
    once by the caller), the design's hardware and delay (the scenario's where the design has
    none; a scenario's own ``[controller]`` is ignored)."""
    spec = designed.spec
    scn = dataclasses.replace(scenario, controller=None)
    hw = flight_hardware(spec, scn)
    return simulate_closed_loop(
        sc,
        scn,
        designed.new_controller(),
        actuators=hw.actuators,
        sensors=hw.sensors,
        delay=hw.delay,
        progress=progress,
    )


def review_design(
    spec: DesignSpec,
    sc: Spacecraft,
    scenarios: Sequence[Scenario] = (),
    *,
    settings: ReviewSettings | None = None,
    progress: Progress | None = None,
    designed: ControllerDesign | None = None,
) -> DesignReview:
    """Review the design ``spec`` on the spacecraft ``sc``: design it, analyse the loop on
    the design plant and on the full linear model, sweep the hinge angle and the modal
    dispersions, compare the linear and nonlinear step, fly the scenarios and evaluate
    every requirement, as far as ``settings`` asks (the steps are listed in the module
    docstring).

    Parameters
    ----------
    spec, sc
        The design and the spacecraft model.
    scenarios
        The design's verification scenarios, already read.
    settings
        What to run (default :class:`ReviewSettings`).
    progress
        ``progress(stage, fraction)``, called as the stages complete.
    designed
        ``design(spec, sc)`` already computed (not redone).

    Returns
    -------
    DesignReview
    """
    s = settings or ReviewSettings()
    clock = _Stages(progress)
    clock.say("design", 0.0)
    d = designed if designed is not None else design(spec, sc)  # the flights fly this one
    clock.mark("design", 0.1)
    plant = d.continuous_loop_plant()
    loop = design_loop(d, plant, d.plant.dispersion_shares())
    # the full model and the dispersion sweep on the other core (acs.forked), meanwhile the
    # nominal analysis, the hinge sweep, the step and the flights here
    side = fork_call(lambda: _side_stages(d, sc, s))
    try:
        a, flexible = _nominal(loop, _dispersions(spec))
        clock.mark("analysis", 0.3)
        sweep, hinged = _hinge_sweep(d, spec, sc, s, a)
        clock.mark("hinge sweep", 0.5)
        step = (
            _step(d, sc, loop, list(plant.state_labels), s)
            if s.step_deg > 0 and a.stability.stable
            else None
        )
        clock.mark("step", 0.55)
        flights = _flights(d, sc, scenarios, clock.say) if s.fly else []
        clock.mark("flights", 0.85)
        results = _requirements(spec, s, a, flexible, sweep, flights)
        clock.mark("requirements", 0.9)
        full, dispersion, side_timings = side.result()
        clock.mark("waiting for the other core", 1.0)
    finally:
        side.cancel()
    clock.timings.update(side_timings)  # their own wall times, overlapping the above
    checks = [_stability("stable-design-plant", "design plant", a)]
    if full is not None:
        checks.append(_stability("stable-full-model", "full linear model", full))
    if not a.stability.stable:  # computed on the other core meanwhile; not reported
        dispersion = None
    return DesignReview(
        spec=spec,
        design=d,
        loop=loop,
        analysis=a,
        flexible=flexible,
        full=full,
        sweep=sweep,
        sweep_hinges=hinged if sweep is not None else (),
        dispersion=dispersion,
        step=step,
        flights=tuple(flights),
        requirements=tuple(results),
        checks=tuple(checks),
        timings=clock.timings,
    )


def _side_stages(
    d: ControllerDesign, sc: Spacecraft, s: ReviewSettings
) -> tuple[LoopAnalysis | None, SweepResult | None, dict[str, float]]:
    """The stages that need nothing from the nominal analysis: the full-model analysis
    and the dispersion sweep (the caller drops the sweep of an unstable design), with
    their wall times."""
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    full = None
    if s.full_model:
        full_loop = design_loop(d, d.continuous_loop_plant_at(sc, full=True))
        full = _analyse(full_loop, settings=AnalysisSettings(points=(LoopPoint.INPUT,)))
    timings["full model"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    dispersion = _dispersion_sweep(d, sc, s) if s.dispersion_sweep else None
    timings["dispersion sweep"] = time.perf_counter() - t0
    return full, dispersion, timings


class _Stages:
    """Progress reports and the wall time of each stage of a review."""

    def __init__(self, progress: Progress | None) -> None:
        self.say: Progress = progress or (lambda stage, fraction: None)
        self.timings: dict[str, float] = {}
        self._t0 = time.perf_counter()

    def mark(self, stage: str, fraction: float) -> None:
        self.timings[stage] = time.perf_counter() - self._t0 - sum(self.timings.values())
        self.say(stage, fraction)


def _nominal(
    loop: FeedbackLoop, disp: list[float]
) -> tuple[LoopAnalysis, dict[float, tuple[ModeStabilisation, ...]]]:
    """The nominal analysis (first dispersion) and the flexible-mode assessment at every
    dispersion the requirements name (none for an unstable loop)."""
    a = _analyse_nominal(loop, disp[0])
    flexible: dict[float, tuple[ModeStabilisation, ...]] = {}
    if a.stability.stable and a.flexible is not None:
        flexible[disp[0]] = a.flexible
        for x in disp[1:]:
            with single_threaded():
                flexible[x] = flexible_modes(loop, uncertainty=ModeUncertainty(freq_uncertainty=x))
    return a, flexible


def _hinge_sweep(
    d: ControllerDesign, spec: DesignSpec, sc: Spacecraft, s: ReviewSettings, a: LoopAnalysis
) -> tuple[SweepResult | None, tuple[str, ...]]:
    """The margins over the hinge angle (every hinge at once) and the hinges swept."""
    hinged = tuple(ap.name for ap in sc.appendages if ap.hinged)
    over = [r for r in spec.requirements if r.params.get("over") == "hinge_angles"]
    if over and not hinged:
        raise AcsInputError(
            f"requirement {over[0].id!r}: over = 'hinge_angles', but the model has no hinge"
        )
    if not ((s.hinge_sweep or over) and s.hinge_sweep_deg and hinged and a.stability.stable):
        return None, hinged

    # every hinge at the same angle: the arrays of one drive axis turn together
    def build(angle: float) -> FeedbackLoop:
        return design_loop(
            d, d.continuous_loop_plant_at(sc, hinge_angles=dict.fromkeys(hinged, angle))
        )

    sweep = margin_sweep(
        build,
        np.radians(s.hinge_sweep_deg),
        parameters=("hinge_angle_rad",),
        settings=AnalysisSettings(flexible=None, points=(LoopPoint.INPUT,)),
        keep_analyses=bool(over),
        analyse=_analyse,
    )
    return sweep, hinged


def _dispersion_sweep(d: ControllerDesign, sc: Spacecraft, s: ReviewSettings) -> SweepResult:
    """The margins over the modal frequency/damping dispersion grid."""

    def build_dispersed(freq_scale: float, zeta_scale: float) -> FeedbackLoop:
        moved = dispersed(sc, freq_scale=freq_scale, zeta_scale=zeta_scale)
        return design_loop(d, d.continuous_loop_plant_at(moved))

    return margin_sweep(
        build_dispersed,
        list(s.dispersion_sweep),
        parameters=("freq_scale", "zeta_scale"),
        settings=AnalysisSettings(flexible=None, points=(LoopPoint.INPUT,)),
        analyse=_analyse,
    )


def _flights(
    d: ControllerDesign, sc: Spacecraft, scenarios: Sequence[Scenario], say: Progress
) -> list[Flight]:
    """Every verification scenario flown with a fresh controller of ``d`` (a failed
    simulation is a flight with its failure)."""
    flights = []
    for k, scn in enumerate(scenarios):
        tf = time.perf_counter()
        try:
            res = fly(
                d,
                sc,
                scn,
                progress=lambda f, k=k: say(
                    f"fly {scenarios[k].name}", 0.65 + 0.3 * (k + f) / len(scenarios)
                ),
            )
            flights.append(Flight(scenario=scn.name, result=res, wall_s=time.perf_counter() - tf))
        except SimulationFailure as exc:
            flights.append(
                Flight(
                    scenario=scn.name,
                    result=None,
                    failure=str(exc),
                    wall_s=time.perf_counter() - tf,
                )
            )
    return flights


def _requirements(
    spec: DesignSpec,
    s: ReviewSettings,
    a: LoopAnalysis,
    flexible: Mapping[float, tuple[ModeStabilisation, ...]],
    sweep: SweepResult | None,
    flights: Sequence[Flight],
) -> list[RequirementResult]:
    """Every requirement of ``spec`` evaluated on the loop analysis or its flight."""
    flown = {f.scenario: f for f in flights}
    results = []
    for r in spec.requirements:
        if r.quantity.context == "loop":
            points = None
            if r.params.get("over") == "hinge_angles" and sweep is not None:
                points = [
                    (f"{math.degrees(p.values[0]):.0f} deg", an)
                    for p, an in zip(sweep.points, sweep.analyses, strict=True)
                ]
            results.append(evaluate_loop_requirement(r, a, flexible, over=points))
        elif r.scenario in flown:
            f = flown[r.scenario]
            results.append(evaluate_scenario_requirement(r, f.result, f.failure))
        elif s.fly:
            raise AcsInputError(
                f"requirement {r.id!r}: scenario {r.scenario!r} was not flown; flown: "
                f"{', '.join(flown) or '(none)'}"
            )
    return results


__all__ = [
    "DesignReview",
    "Flight",
    "ReviewSettings",
    "StabilityCheck",
    "fly",
    "review_design",
]
