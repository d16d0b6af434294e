"""One call from a :class:`~acs.design.spec.DesignSpec` to a designed controller.

:func:`design` linearises and truncates the model at the design's operating point, builds
the design plant (hinge drives closed, :mod:`acs.design.synthesis_model`), samples it with the
design's rate and delay, designs the controller of the chosen family, checks the sampled
closed loop on the truncated plant (Schur) and runs the PBH test on the design model
(modes named). The result, :class:`ControllerDesign`, hands out fresh controller objects
for simulation (:meth:`ControllerDesign.new_controller`) and the discrete compensator for
linear analysis (:attr:`ControllerDesign.compensator`, loop broken at the plant input:
inputs the measured signals, outputs ``T_x, T_y, T_z``; for the MPC its unconstrained
linear equivalent).

PD + notch design steps: (1) roll-off; (2) the bandwidth, given or from the target
rigid-body phase margin with the current filters; (3) automatic notches at the coupled
flexible modes (:mod:`acs.design.placement`) plus the explicit ones; (4) with a phase-margin
target, repeat 2-3 until the bandwidth settles (relative change below 0.1 %, at most 6
rounds), then place the notches once more with the final gains, so the bandwidth accounts
for the notches' phase cost at crossover (a given bandwidth needs a single placement).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numpy as np
from numpy.typing import NDArray

from acs.design.errors import DesignError
from acs.design.filters import FilterChain, butterworth_rolloff
from acs.design.hardware import estimator_sensors, hinge_drives, wheel_axes
from acs.design.kalman import Estimator, design_estimator
from acs.design.lqg import (
    Regulator,
    closed_loop_matrix,
    design_regulator,
    lqg_compensator,
    theta_selector,
)
from acs.design.mpc import MpcController, MpcDesign, design_mpc
from acs.design.pbh import ModeLoss, sampled_losses
from acs.design.pid import (
    PdCompensator,
    PdGains,
    RigidMargins,
    bandwidth_for_phase_margin,
    pd_compensator,
    rigid_margins,
)
from acs.design.placement import NotchPlacement, place_notches
from acs.design.riccati import damping_of
from acs.design.spec import (
    ControllerFamily,
    Decoupling,
    DesignSpec,
    EstimatorOptions,
    LqgSpec,
    MpcSpec,
    PdNotchSpec,
)
from acs.design.synthesis_model import TORQUE, DesignPlant, SampledPlant, design_plant, sample
from acs.hardware.controller import ALPHA_REF_NAMES, DiscreteController, LinearController
from acs.model.spec import Spacecraft
from acs.model.truncated_model import linear_model
from acs.model.truncation import TruncationReport

FloatArray = NDArray[np.float64]

__all__ = ["ControllerDesign", "PdNotchDetails", "design"]


@dataclass(frozen=True, kw_only=True)
class PdNotchDetails:
    """What the PD + notch design produced."""

    compensator: PdCompensator
    placement: NotchPlacement | None
    margins: tuple[RigidMargins, RigidMargins, RigidMargins]
    rounds: int


@dataclass(frozen=True, kw_only=True)
class ControllerDesign:
    """A designed controller and everything needed to analyse and fly it."""

    spec: DesignSpec
    plant: DesignPlant
    sampled: SampledPlant
    truncation: tuple[TruncationReport, ...]
    compensator: ct.StateSpace
    closed_loop_poles: NDArray[Any]
    losses: tuple[ModeLoss, ...]
    details: PdNotchDetails | Regulator | MpcDesign
    estimator: Estimator | None = None
    warnings: tuple[str, ...] = field(default_factory=tuple)

    @property
    def family(self) -> ControllerFamily:
        return self.spec.family

    @property
    def dt(self) -> float:
        return self.sampled.dt

    @property
    def stable(self) -> bool:
        """Sampled closed loop on the truncated plant is Schur stable."""
        return bool(np.all(np.abs(self.closed_loop_poles) < 1.0))

    @property
    def feedback_compensator(self) -> ct.StateSpace:
        """:attr:`compensator` without its reference inputs (``alpha_ref_*``): the feedback
        part, from the measured signals to ``T_x, T_y, T_z`` (``u = +K y``: positive
        feedback convention, the sign is inside ``K``)."""
        comp = self.compensator
        keep = [i for i, n in enumerate(comp.input_labels) if n not in ALPHA_REF_NAMES]
        return ct.ss(
            comp.A,
            np.asarray(comp.B)[:, keep],
            comp.C,
            np.asarray(comp.D)[:, keep],
            dt=comp.dt,
            inputs=[comp.input_labels[i] for i in keep],
            outputs=list(comp.output_labels),
            states=list(comp.state_labels),
            name=f"{comp.name}_feedback",
        )

    def loop_plant(self) -> ct.StateSpace:
        """The truncated plant as the discrete controller sees it: zero-order hold, the
        design's computational delay (fractional delays exact, as the extra states
        ``T_*_prev``), inputs ``T_x, T_y, T_z``, outputs every state and pointing output of
        the design plant (the measured signals among them)."""
        return _loop_plant(self.plant, self.sampled, name=f"{self.spec.name}_plant")

    def loop_plant_at(
        self,
        sc: Spacecraft,
        *,
        hinge_angles: dict[str, float] | None = None,
        full: bool = False,
    ) -> ct.StateSpace:
        """:meth:`loop_plant` rebuilt at other hinge angles (rad; unnamed hinges keep the
        design's) and/or with every mode of ``sc`` kept (``full=True``: the untruncated
        linear model, for spillover). Same sampling, delay and hinge drives; the controller
        is not redesigned."""
        spec = self.spec
        plant = _plant_at(spec, sc, hinge_angles=hinge_angles, full=full)
        sampled = sample(plant, dt=spec.sampling.dt, delay=spec.sampling.delay)
        return _loop_plant(plant, sampled, name=f"{spec.name}_plant")

    def continuous_loop_plant(self, plant: DesignPlant | None = None) -> ct.StateSpace:
        """The truncated continuous plant the loop analysis samples itself (with
        :meth:`loop_delays`, exactly, so that its physical modes stay known): inputs ``T_x,
        T_y, T_z``, outputs every state and pointing output of the design plant."""
        p = plant or self.plant
        sys = p.sys
        return ct.ss(
            sys.A,
            p.input_matrix(TORQUE),
            sys.C,
            np.asarray(sys.D, dtype=float)[:, 0:3],
            inputs=list(TORQUE),
            outputs=list(sys.output_labels),
            states=list(sys.state_labels),
            name=f"{self.spec.name}_plant",
        )

    def continuous_loop_plant_at(
        self,
        sc: Spacecraft,
        *,
        hinge_angles: dict[str, float] | None = None,
        full: bool = False,
    ) -> ct.StateSpace:
        """:meth:`continuous_loop_plant` rebuilt as :meth:`loop_plant_at` rebuilds."""
        return self.continuous_loop_plant(
            _plant_at(self.spec, sc, hinge_angles=hinge_angles, full=full)
        )

    def loop_delays(self) -> tuple[float, dict[str, float]]:
        """``(actuation delay s, {sensor: latency s})`` the design flies with: the
        computational delay, and the star tracker's latency on the attitude signals
        ``theta_*`` (:class:`acs.hardware.sensors.StarTracker`, as :mod:`acs.verify` flies it)."""
        sensors = self.spec.sensors
        st = None if sensors is None else sensors.star_tracker
        lat = 0.0 if st is None else float(st.latency)
        measured = set(self.feedback_compensator.input_labels)
        theta = {n: lat for n in ("theta_x", "theta_y", "theta_z") if n in measured and lat}
        return float(self.spec.sampling.delay), theta

    def new_controller(self) -> DiscreteController:
        """A fresh controller object for one simulation run."""
        if isinstance(self.details, MpcDesign):
            return MpcController(self.details, name=self.spec.name)
        return LinearController(self.compensator, name=self.spec.name)


def _plant_at(
    spec: DesignSpec,
    sc: Spacecraft,
    *,
    hinge_angles: dict[str, float] | None,
    full: bool,
) -> DesignPlant:
    """The design plant of ``spec`` on ``sc`` at other hinge angles and/or untruncated."""
    angles = dict(spec.plant.hinge_angles)
    angles.update(hinge_angles or {})
    lin, _ = linear_model(
        sc,
        reference=spec.plant.reference,
        hinge_angles=angles,
        truncation=None if full else spec.plant.truncation,
        static_correction=False if full else spec.plant.static_correction,
        name=spec.name,
    )
    return design_plant(lin, hinge_drives=hinge_drives(spec.actuators))


def _loop_plant(plant: DesignPlant, sp: SampledPlant, *, name: str) -> ct.StateSpace:
    Phi, G, _, _, names = sp.augmented()
    C, D = plant.output_matrix(tuple(plant.sys.output_labels))
    n, na = sp.n, Phi.shape[0]
    Ca = np.hstack([C, np.zeros((C.shape[0], na - n))])
    Da = D[:, 0:3] if not sp.has_delay else np.zeros((C.shape[0], 3))
    if sp.has_delay:
        # y_k = C x_k (+ D u applied now: the held u_{k-1} for a delayed loop)
        Ca[:, n:] = D[:, 0:3]
    return ct.ss(
        Phi,
        G,
        Ca,
        Da,
        dt=sp.dt,
        inputs=list(TORQUE),
        states=list(names),
        outputs=list(plant.sys.output_labels),
        name=name,
    )


def design(spec: DesignSpec, sc: Spacecraft) -> ControllerDesign:
    """Design the controller of ``spec`` on the spacecraft ``sc``.

    Linearises and truncates ``sc`` at the design's operating point, builds and samples
    the design plant, designs the PD + notch, LQG or MPC controller, computes the sampled
    closed-loop poles on the truncated plant and runs the PBH test (see the module docstring).

    Parameters
    ----------
    spec
        The design (plant options, sampling, controller family and its settings,
        actuators and sensors).
    sc
        The spacecraft model.

    Returns
    -------
    ControllerDesign
        The plant, the discrete compensator (for the MPC its unconstrained linear
        equivalent), the closed-loop poles, the PBH losses, the family's details and the
        warnings; an unstable sampled closed loop is a warning, not an error.

    Raises
    ------
    DesignError
        Settings the design steps reject (propagated from them).
    """
    lin, reports = linear_model(
        sc,
        reference=spec.plant.reference,
        hinge_angles=dict(spec.plant.hinge_angles),
        truncation=spec.plant.truncation,
        static_correction=spec.plant.static_correction,
        name=spec.name,
    )
    plant = design_plant(lin, hinge_drives=hinge_drives(spec.actuators))
    sampled = sample(plant, dt=spec.sampling.dt, delay=spec.sampling.delay)
    warnings = list(lin.warnings)
    estimator: Estimator | None = None
    details: PdNotchDetails | Regulator | MpcDesign
    c = spec.controller
    if isinstance(c, PdNotchSpec):
        details = _design_pd(spec, c, plant)
        if details.placement is not None:
            warnings.extend(details.placement.warnings)
        comp = details.compensator.discrete
        measured = tuple(comp.input_labels)
    elif isinstance(c, LqgSpec):
        estimator = _estimator(spec, c.estimator, plant, sampled)
        details = design_regulator(plant, sampled, c.weights)
        comp = lqg_compensator(
            details,
            estimator,
            dt=sampled.dt,
            C_theta=theta_selector(plant),
            J_ff=plant.J if c.feedforward else None,
            name=spec.name,
        )
        measured = estimator.measurement_names
    else:
        assert isinstance(c, MpcSpec)
        estimator = _estimator(spec, c.estimator, plant, sampled)
        details = design_mpc(
            plant,
            sampled,
            estimator,
            c.weights,
            c.settings,
            name=spec.name,
            wheel_axes=wheel_axes(spec.actuators),
        )
        comp = details.linear_equivalent
        measured = estimator.measurement_names
    Acl = closed_loop_matrix(sampled, comp, measurement=measured)
    poles = np.linalg.eigvals(Acl)
    sensed = [m for m in measured if m in plant.state_names]
    Cm = np.zeros((len(sensed), plant.n))
    for i, m in enumerate(sensed):
        Cm[i, list(plant.state_names).index(m)] = 1.0
    losses = sampled_losses(
        plant.A,
        plant.input_matrix(TORQUE),
        Cm,
        sampled.Phi,
        sampled.G0 + sampled.G1,
        state_names=plant.state_names,
        dt=sampled.dt,
    )
    if not np.all(np.abs(poles) < 1.0):
        warnings.append(
            f"the sampled closed loop on the truncated plant is unstable: largest |z| = "
            f"{np.abs(poles).max():.6f}"
        )
    return ControllerDesign(
        spec=spec,
        plant=plant,
        sampled=sampled,
        truncation=reports,
        compensator=comp,
        closed_loop_poles=poles,
        losses=losses,
        details=details,
        estimator=estimator,
        warnings=tuple(warnings),
    )


def _estimator(
    spec: DesignSpec, opts: EstimatorOptions, plant: DesignPlant, sampled: SampledPlant
) -> Estimator:
    sensors = estimator_sensors(
        spec.sensors,
        hinges=plant.hinge_names,
        estimate_gyro_bias=opts.estimate_gyro_bias,
        use_encoders=opts.use_encoders,
    )
    return design_estimator(plant, sampled, sensors=sensors, noise=opts.noise)


def _explicit_chains(c: PdNotchSpec, dt: float) -> tuple[FilterChain, FilterChain, FilterChain]:
    """Per axis: the roll-off and the design file's explicit notches (below Nyquist)."""
    nyq = 0.5 / dt
    base = FilterChain()
    if c.rolloff_hz is not None:
        if c.rolloff_hz >= nyq:
            raise DesignError(
                f"controller.rolloff.freq_hz = {c.rolloff_hz:g} Hz is not below the Nyquist "
                f"frequency {nyq:g} Hz"
            )
        base = FilterChain(sections=butterworth_rolloff(c.rolloff_hz, order=c.rolloff_order))
    explicit: list[FilterChain] = [base, base, base]
    for ns in c.notches:
        if ns.notch.freq_hz >= nyq:
            raise DesignError(
                f"notch at {ns.notch.freq_hz:g} Hz is not below the Nyquist frequency {nyq:g} Hz"
            )
        for ax in ns.axes:
            explicit[ax] = FilterChain(sections=explicit[ax].sections + (ns.notch,))
    return explicit[0], explicit[1], explicit[2]


def _design_pd(spec: DesignSpec, c: PdNotchSpec, plant: DesignPlant) -> PdNotchDetails:
    """Design a PD + roll-off + notch controller: the explicit filter chains, the gains,
    the automatic notches alternated with the gains until the bandwidth settles, then
    the compensator and its rigid-body margins per axis."""
    dt, delay = spec.sampling.dt, spec.sampling.delay
    J = plant.J
    J_dec = J if c.decoupling is Decoupling.INERTIA else np.diag(np.diag(J))
    base_chains = _explicit_chains(c, dt)
    chains = base_chains
    placement = None

    def place(gains: PdGains) -> NotchPlacement:
        assert c.notch_policy is not None
        fc = max(
            rigid_margins(gains, ax, filters=chains[ax], dt=dt, delay=delay).crossover_hz
            for ax in range(3)
        )
        return place_notches(
            plant,
            gains,
            base=base_chains,
            J_dec=J_dec,
            dt=dt,
            delay=delay,
            crossover_hz=fc,
            policy=c.notch_policy,
        )

    rounds = 0
    gains = _gains(c, chains, dt, delay)
    if c.notch_policy is not None:
        # A given bandwidth does not depend on the filters: one placement. A phase-margin
        # target does: alternate bandwidth and placement until the bandwidth settles
        # (0.1 %), then place once more with the final gains so the flexible-mode
        # criterion holds exactly for the gains flown (the margin may end a little off
        # its target; the summary reports it).
        for rounds in range(1, 7):  # noqa: B007 - reported
            placement = place(gains)
            chains = placement.chains
            if c.phase_margin_deg is None:
                break
            new = _gains(c, chains, dt, delay)
            settled = (
                max(abs(a - b) / b for a, b in zip(new.omega_n, gains.omega_n, strict=True)) < 1e-3
            )
            gains = new
            if settled:
                break
        if c.phase_margin_deg is not None:
            placement = place(gains)
            chains = placement.chains
    comp = pd_compensator(
        gains,
        J_dec=J_dec,
        filters=chains,
        dt=dt,
        J_ff=J if c.feedforward else None,
        name=spec.name,
    )
    margins = tuple(
        rigid_margins(gains, ax, filters=chains[ax], dt=dt, delay=delay) for ax in range(3)
    )
    return PdNotchDetails(
        compensator=comp,
        placement=placement,
        margins=(margins[0], margins[1], margins[2]),
        rounds=rounds,
    )


def _gains(c: PdNotchSpec, chains: tuple[FilterChain, ...], dt: float, delay: float) -> PdGains:
    if c.bandwidth_hz is not None:
        return PdGains.uniform(
            bandwidth_hz=c.bandwidth_hz, zeta=c.zeta, integral_ratio=c.integral_ratio
        )
    assert c.phase_margin_deg is not None
    wns = [
        bandwidth_for_phase_margin(
            phase_margin_deg=c.phase_margin_deg,
            zeta=c.zeta,
            dt=dt,
            delay=delay,
            filters=chains[ax],
            integral_ratio=c.integral_ratio,
        )[0]
        for ax in range(3)
    ]
    return PdGains(
        omega_n=(wns[0], wns[1], wns[2]), zeta=(c.zeta,) * 3, integral_ratio=c.integral_ratio
    )


def pole_table(
    poles: NDArray[Any], dt: float, *, physical: NDArray[Any] | None = None
) -> list[dict[str, Any]]:
    """Closed-loop poles as ``{freq_hz, zeta, abs_z, aliased}``, slowest first, one per pair.
    With the plant's continuous poles ``physical``, a discrete pole near a mode's sampled
    image keeps its physical frequency (:func:`acs.analysis.sampling.unfold_poles`;
    ``aliased``: above the Nyquist frequency); without them ``log(z)/dt`` folds such modes."""
    from acs.analysis.sampling import unfold_poles

    rows = []
    keep = np.asarray([z for z in poles if z.imag >= -1e-12], complex)
    if physical is not None and keep.size:
        s_all, _ = unfold_poles(keep, dt, np.asarray(physical, complex))
    else:
        s_all = None
    for i, z in enumerate(keep):
        f, zeta = damping_of(complex(z), dt=dt)
        aliased = False
        if s_all is not None and np.isfinite(s_all[i]):
            s = s_all[i]
            wn = abs(s)
            f, zeta = wn / (2 * math.pi), (-s.real / wn if wn > 0 else 1.0)
            aliased = bool(abs(s.imag) > math.pi / dt)
        rows.append(
            {
                "freq_hz": f if math.isfinite(f) else 0.0,
                "zeta": zeta,
                "abs_z": float(abs(z)),
                "aliased": aliased,
            }
        )
    rows.sort(key=lambda r: r["freq_hz"] * max(r["zeta"], 1e-9))
    return rows
