"""Closed-loop simulation on the full nonlinear model (every mode kept).

:func:`simulate_closed_loop` flies a :class:`~acs.verify.scenario.Scenario` with a
:class:`~acs.hardware.controller.Controller`. At every sample ``t_k = k dt`` (``dt`` the
controller's period):

1. the sensors measure the true state (star tracker with latency and its own rate, gyro,
   encoders; :mod:`acs.hardware.sensors`);
2. ``controller.step(measurement, t_k)`` returns the command;
3. the actuators turn it into plant inputs (wheel allocation and limits, ideal torque);
4. the plant is integrated to ``t_{k+1}`` in one casadi call
   (:class:`~acs.sim.integrator.IntervalIntegrator`): the previous command is held for the
   computational delay ``delay * dt``, then the new one (zero-order hold), disturbance
   torques are sampled at the integrator-step midpoints, wheel friction and hinge-drive loops
   act continuously (:mod:`acs.verify.dynamics`).

No Python runs per integrator step; for a linear controller none runs per sample either
(:mod:`acs.verify.fused`: the same loop as one casadi function over many samples, same
results to round-off; ``fused=False`` forces this loop). A non-finite state or a body rate
beyond the scenario's ``rate_limit`` stops the run with :class:`SimulationFailure` (time
and state in the message).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from acs.errors import AcsInputError
from acs.hardware.actuators import ActuatorSet, ReactionWheels
from acs.hardware.controller import Controller, command_names, measurement_names
from acs.hardware.sensors import SensorModel, SensorSuite
from acs.keys import content_key
from acs.memo import Memo
from acs.model.attitude import FloatArray, qconj, qmul, rotate_inverse, to_rotvec
from acs.model.nonlinear import Formulation, NonlinearPlant
from acs.model.spec import Spacecraft
from acs.sim.budget import check_budget
from acs.sim.integrator import (
    IntegrationMethod,
    IntervalIntegrator,
    Segment,
    SolveIvpIntegrator,
    interval_segments,
)
from acs.sim.plant_dynamics import PlantDynamics, plant_dynamics
from acs.verify.dynamics import ClosedLoopDynamics
from acs.verify.failure import SimulationFailure, state_summary
from acs.verify.fused import fly_fused, fusable
from acs.verify.postprocess import build_result
from acs.verify.reference import SlewReference
from acs.verify.result import SimulationResult
from acs.verify.sample_loop import fly_per_sample
from acs.verify.scenario import IntegratorSettings, Scenario, check_scenario
from acs.verify.schedule import LoopSetup, Schedule, latency_index, make_schedule

__all__ = ["SimulationFailure", "build_plant", "locked_inertia", "simulate_closed_loop"]


#: the truth plant and its compiled dynamics, per spacecraft object (:mod:`acs.memo`)
_PLANTS: Memo[tuple[NonlinearPlant, PlantDynamics]] = Memo("verify.plants", maxsize=8)


def build_plant(
    sc: Spacecraft,
    *,
    gravity_gradient: bool,
    wheels: ReactionWheels | None,
    formulation: Formulation = Formulation.EXACT,
) -> tuple[NonlinearPlant, PlantDynamics]:
    """The truth plant (all modes) and its compiled dynamics, kept per spacecraft object."""

    def make() -> tuple[NonlinearPlant, PlantDynamics]:
        plant = NonlinearPlant(
            sc,
            formulation=formulation,
            gravity_gradient=gravity_gradient,
            wheels=None if wheels is None else wheels.wheel_set(),
        )
        return plant, plant_dynamics(plant)

    key = (
        gravity_gradient,
        formulation,
        None if wheels is None else (content_key(wheels.axes), content_key(wheels.J_spin)),
    )
    return _PLANTS.get(key, make, owner=sc)


def locked_inertia(plant: NonlinearPlant, x: FloatArray) -> FloatArray:
    """Whole-satellite inertia (appendages frozen, wheels included) at state ``x``."""
    w = np.zeros(plant.layout.nw)
    M = np.array(plant.f_mass_rhs(x, w)[0])
    J = M[0:3, 0:3]
    if plant.wheels is not None:
        J = J + plant.wheels.spin_inertia_matrix()
    return J


def simulate_closed_loop(
    sc: Spacecraft,
    scenario: Scenario,
    controller: Controller,
    *,
    actuators: ActuatorSet | None = None,
    sensors: SensorSuite | None = None,
    delay: float | None = None,
    seed: int | None = None,
    formulation: Formulation = Formulation.EXACT,
    progress: Callable[[float], None] | None = None,
    fused: bool = True,
) -> SimulationResult:
    """Fly ``scenario`` on the nonlinear model of ``sc`` with ``controller``.

    Parameters
    ----------
    sc
        The spacecraft (every mode of every appendage is simulated).
    scenario
        Initial conditions, reference, hinge profiles, disturbances, duration, settings.
    controller
        Any :class:`~acs.hardware.controller.Controller`; its ``dt`` is the sample period.
    actuators, sensors
        Hardware; default: the scenario's, else ideal torque and perfect sensors.
    delay
        Computational delay as a fraction of ``dt`` in [0, 1]; default the scenario's, else 0.
    seed
        Noise seed; default the scenario's.
    progress
        Called with the completed fraction (0..1) about every 1 % of the run.
    fused
        Run a linear controller in the fused loop (:mod:`acs.verify.fused`, same results);
        ``False`` forces the per-sample loop.

    Returns
    -------
    SimulationResult
    """
    wall0 = time.perf_counter()
    run = _run_inputs(sc, scenario, controller, actuators, sensors, delay, seed)
    plant, dyn = build_plant(
        sc,
        gravity_gradient=scenario.gravity_gradient,
        wheels=run.actuators.wheels,
        formulation=formulation,
    )
    setup, sched, x = _loop_setup(sc, scenario, controller, run, plant, dyn, progress)
    fused = fused and fusable(controller, setup.sens, setup.integ, setup.lat_idx)
    if fused:

        def fail(msg: str, *, t: float, x: FloatArray) -> SimulationFailure:
            return SimulationFailure(msg, t=t, state=state_summary(plant, x))

        rec = fly_fused(x, sched, setup, fail=fail)
    else:
        rec = fly_per_sample(x, sched, setup)
    record = dataclasses.replace(rec, manoeuvre=_manoeuvre(scenario, rec.X[0, 0:4], sched.ref.q[0]))
    info = _info(run, scenario, setup.integ, sched, dyn.compiled, fused, formulation, controller)
    result = build_result(
        record,
        sc=sc,
        plant=plant,
        cl=setup.cl,
        actuators=run.actuators,
        scenario=scenario,
        controller_name=_name(controller),
        info=info,
    )
    result.info["wall_time_s"] = time.perf_counter() - wall0
    result.info["real_time_factor"] = float(sched.t[-1]) / result.info["wall_time_s"]
    return result


def _loop_setup(
    sc: Spacecraft,
    scenario: Scenario,
    controller: Controller,
    run: _RunInputs,
    plant: NonlinearPlant,
    dyn: PlantDynamics,
    progress: Callable[[float], None] | None,
) -> tuple[LoopSetup, Schedule, FloatArray]:
    """The loop's setup, schedule and initial augmented state; the controller checked
    against the signals and reset."""
    PL = plant.layout
    cl = ClosedLoopDynamics(plant, dyn, run.actuators)
    segments = interval_segments(run.dt, run.delay, run.h_max)
    integ = _integrator(cl, segments, scenario.integrator, plant, run.actuators)
    drives = tuple(PL.hinge_names[i] for i in cl.layout.drive_hinges)
    sched = make_schedule(sc, scenario, integ, run.dt, drives)
    x = _initial_state(plant, cl, scenario, sched, run.actuators)
    meas_names = measurement_names(PL.hinge_names, PL.n_wheels)
    check = getattr(controller, "check_signals", None)
    if callable(check):
        check(meas_names, command_names(PL.hinge_names))
    controller.reset()
    sens = SensorModel(
        run.sensors, dt=run.dt, n_samples=sched.t.size, n_hinges=PL.nh, seed=run.seed
    )
    setup = LoopSetup(
        plant=plant, cl=cl, integ=integ, controller=controller, sens=sens,
        lat_idx=latency_index(sched.t, sched.t_steps, run.sensors.latency),
        actuators=run.actuators, settings=scenario.integrator, meas_names=meas_names,
        progress=progress,
    )  # fmt: skip
    return setup, sched, x


@dataclass(frozen=True, kw_only=True)
class _RunInputs:
    """The run's hardware, delay (samples), seed, sample period and longest integrator step,
    defaults resolved and checked."""

    actuators: ActuatorSet
    sensors: SensorSuite
    delay: float
    seed: int
    dt: float
    h_max: float


def _run_inputs(
    sc: Spacecraft,
    scenario: Scenario,
    controller: Controller,
    actuators: ActuatorSet | None,
    sensors: SensorSuite | None,
    delay: float | None,
    seed: int | None,
) -> _RunInputs:
    """The arguments of :func:`simulate_closed_loop` with the scenario's defaults, checked
    (delay, sample period, duration, step budget, scenario against model and hardware)."""
    actuators = actuators or scenario.actuators or ActuatorSet()
    sensors = sensors or scenario.sensors or SensorSuite()
    delay = float(
        scenario.delay
        if delay is None and scenario.delay is not None
        else (0.0 if delay is None else delay)
    )
    if not 0.0 <= delay <= 1.0:
        raise AcsInputError(f"delay must be in [0, 1] samples, got {delay}")
    seed = scenario.seed if seed is None else int(seed)
    dt = float(getattr(controller, "dt", np.nan))
    if not (np.isfinite(dt) and dt > 0.0):
        raise AcsInputError(f"controller sample period must be > 0 s, got {dt}")
    if scenario.duration < dt:
        raise AcsInputError(
            f"duration_s = {scenario.duration:g} s is shorter than one controller sample "
            f"period ({dt:g} s)",
            where=scenario.source,
        )
    settings = scenario.integrator
    h_max = dt if settings.max_step is None else min(settings.max_step, dt)
    check_budget(
        duration=scenario.duration,
        step=h_max,
        step_field="the integrator step (integrator.max_step_s, else the sample period)",
        output_step=dt,
        output_field="the controller sample period",
        where=scenario.source,
    )
    check_scenario(sc, scenario, actuators)
    return _RunInputs(
        actuators=actuators, sensors=sensors, delay=delay, seed=seed, dt=dt, h_max=h_max
    )


def _integrator(
    cl: ClosedLoopDynamics,
    segments: tuple[Segment, ...],
    settings: IntegratorSettings,
    plant: NonlinearPlant,
    actuators: ActuatorSet,
) -> IntervalIntegrator | SolveIvpIntegrator:
    """The scenario's integrator over one controller interval."""
    if settings.method is IntegrationMethod.SOLVE_IVP:
        return SolveIvpIntegrator(
            cl.f,
            cl.jac,
            segments,
            method=settings.scipy_method,
            rtol=settings.rtol,
            atol=settings.atol,
        )
    return IntervalIntegrator(
        cl.f,
        cl.jac,
        segments,
        f_graph=cl.f_graph,
        compile=settings.compile,
        method=settings.method,
        cache_key=(content_key(actuators), segments, settings.method),
        cache_owner=plant,
    )


def _info(
    run: _RunInputs,
    scenario: Scenario,
    integ: IntervalIntegrator | SolveIvpIntegrator,
    sched: Schedule,
    compiled_plant: bool,
    fused: bool,
    formulation: Formulation,
    controller: Controller,
) -> dict[str, object]:
    """The result's ``info``: how the run was made."""
    settings = scenario.integrator
    return {
        "sample_period_s": run.dt,
        "delay_samples": run.delay,
        "n_samples": int(sched.t.size),
        "integrator": (
            f"{settings.method.name} (exponential Runge-Kutta, Cox & Matthews 2002)"
            if settings.method is not IntegrationMethod.SOLVE_IVP
            else f"scipy solve_ivp {settings.scipy_method} rtol={settings.rtol:g} "
            f"atol={settings.atol:g}"
        ),
        "integrator_steps_per_sample": integ.n_steps,
        "integrator_step_s": [seg.h for seg in integ.segments],
        "relinearisations": integ.n_relin,
        "compiled_interval": integ.compiled,
        "compiled_plant": compiled_plant,
        "fused_loop": fused,
        "seed": run.seed,
        "formulation": formulation.value,
        "gravity_gradient": scenario.gravity_gradient,
        "controller_discretisation": _discretisation(controller),
        "actuator": "wheels" if run.actuators.wheels is not None else "ideal",
        "duration_s": float(sched.t[-1]),
    }


def _initial_state(
    plant: NonlinearPlant,
    cl: ClosedLoopDynamics,
    scenario: Scenario,
    sched: Schedule,
    actuators: ActuatorSet,
) -> FloatArray:
    """The augmented initial state (defaults: :class:`~acs.verify.scenario.InitialConditions`)."""
    PL, AL = plant.layout, cl.layout
    init = scenario.initial
    ref = sched.ref
    q0 = ref.q[0] if init.quaternion is None else init.quaternion
    omega0 = (
        rotate_inverse(qmul(qconj(ref.q[0]), q0), ref.omega[0])
        if init.omega is None
        else init.omega
    )
    phi0 = {h: float(sched.phi_cmd[0, j]) for j, h in enumerate(sched.drive_names)}
    phi0.update(init.hinge_angles)
    phi_dot0 = dict(sched.rate0)
    phi_dot0.update(init.hinge_rates)
    x0 = plant.initial_state(
        quat=q0,
        omega=omega0,
        phi=phi0,
        phi_dot=phi_dot0,
        q=dict(init.modal),
        q_dot=dict(init.modal_rates),
    )
    wheels = actuators.wheels
    if wheels is not None:
        x0[PL.wheels] = wheels.bias_momentum if init.wheel_momentum is None else init.wheel_momentum
    x = np.zeros(AL.nx)
    x[: PL.nx] = x0
    x[AL.phi_c] = sched.phi_cmd[0]
    return x


def _manoeuvre(
    scenario: Scenario, q0: FloatArray, q_ref0: FloatArray
) -> tuple[float, FloatArray | None, float]:
    """``(angle, axis, end time)`` of the manoeuvre (metrics module docstring)."""

    ref = scenario.reference
    if isinstance(ref, SlewReference):
        rv = ref.rotation
        ang = float(np.linalg.norm(rv))
        return ang, (rv / ang if ang > 0 else None), ref.end_time
    e0 = to_rotvec(qmul(qconj(q_ref0), q0))
    ang = float(np.linalg.norm(e0))
    return ang, (-e0 / ang if ang > 1e-15 else None), 0.0


def _name(controller: Controller) -> str:
    return str(getattr(controller, "name", type(controller).__name__))


def _discretisation(controller: Controller) -> str:
    d = getattr(controller, "discretisation", None)
    if d is not None:
        return str(getattr(d, "value", d))
    ss = getattr(controller, "ss", None)
    if ss is not None and ss.nstates == 0:
        return "static gain (no discretisation needed)"
    return "designed in discrete time" if ss is not None else "nonlinear (not applicable)"
