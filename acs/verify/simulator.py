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
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from acs.errors import AcsError, AcsInputError
from acs.hardware.actuators import ActuatorSet, IdealTorque, ReactionWheels
from acs.hardware.controller import (
    Command,
    Controller,
    Measurement,
    command_names,
    measurement_names,
)
from acs.hardware.sensors import SensorModel, SensorSuite
from acs.keys import content_key
from acs.memo import Memo
from acs.model.attitude import FloatArray, nlerp, qconj, qmul, rotate_inverse, to_rotvec
from acs.model.nonlinear import Formulation, NonlinearPlant
from acs.model.spec import Spacecraft
from acs.sim.budget import check_budget
from acs.sim.dynamics import PlantDynamics, plant_dynamics
from acs.sim.integrator import (
    IntegrationMethod,
    IntervalIntegrator,
    SolveIvpIntegrator,
    interval_segments,
)
from acs.verify.dynamics import ClosedLoopDynamics
from acs.verify.fused import fly_fused, fusable
from acs.verify.postprocess import (
    NONFINITE,
    RunRecord,
    build_result,
    command_message,
    loop_record,
    measurement_vector,
    rate_message,
)
from acs.verify.reference import ReferenceSamples, SlewReference, disturbance_torque
from acs.verify.result import SimulationResult
from acs.verify.scenario import IntegratorSettings, Scenario, check_scenario


class SimulationFailure(AcsError):
    """The plant integration failed (non-finite state, runaway rate, bad controller output)."""

    def __init__(self, message: str, *, t: float, state: dict[str, float] | None = None) -> None:
        self.t = t
        self.state = state or {}
        detail = ", ".join(f"{k} = {v:.6g}" for k, v in self.state.items())
        super().__init__(f"t = {t:.6g} s: {message}" + (f" (state: {detail})" if detail else ""))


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


def _state_summary(plant: NonlinearPlant, x: FloatArray) -> dict[str, float]:
    L = plant.layout
    out = {f"omega_{a}": float(x[L.u.start + i]) for i, a in enumerate("xyz")}
    out["|quat|"] = float(np.linalg.norm(x[L.quat]))
    for i, h in enumerate(L.hinge_names):
        out[f"{h}_phi"] = float(x[L.s.start + i])
    if L.ns > L.nh:
        out["max|q|"] = float(np.max(np.abs(x[L.s][L.nh :])))
    return out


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
    wheels = actuators.wheels
    plant, dyn = build_plant(
        sc, gravity_gradient=scenario.gravity_gradient, wheels=wheels, formulation=formulation
    )
    PL = plant.layout
    cl = ClosedLoopDynamics(plant, dyn, actuators)
    AL = cl.layout
    segments = interval_segments(dt, delay, h_max)
    if settings.method is IntegrationMethod.SOLVE_IVP:
        integ: IntervalIntegrator | SolveIvpIntegrator = SolveIvpIntegrator(
            cl.f,
            cl.jac,
            segments,
            method=settings.scipy_method,
            rtol=settings.rtol,
            atol=settings.atol,
        )
    else:
        integ = IntervalIntegrator(
            cl.f,
            cl.jac,
            segments,
            f_graph=cl.f_graph,
            compile=settings.compile,
            method=settings.method,
            cache_key=(content_key(actuators), segments, settings.method),
            cache_owner=plant,
        )
    sched = _schedule(sc, scenario, integ, dt, tuple(PL.hinge_names[i] for i in AL.drive_hinges))
    x = _initial_state(plant, cl, scenario, sched, actuators)
    meas_names = measurement_names(PL.hinge_names, PL.n_wheels)
    check = getattr(controller, "check_signals", None)
    if callable(check):
        check(meas_names, command_names(PL.hinge_names))
    controller.reset()
    sens = SensorModel(sensors, dt=dt, n_samples=sched.t.size, n_hinges=PL.nh, seed=seed)
    lat_idx = _latency_index(sched.t, sched.t_steps, sensors.latency)
    fused = fused and fusable(controller, sens, integ, lat_idx)
    kw = dict(plant=plant, cl=cl, integ=integ, controller=controller, sens=sens,
              actuators=actuators, settings=scenario.integrator, meas_names=meas_names,
              progress=progress)  # fmt: skip
    if fused:

        def fail(msg: str, *, t: float, x: FloatArray) -> SimulationFailure:
            return SimulationFailure(msg, t=t, state=_state_summary(plant, x))

        rec = fly_fused(x, sched, lat_idx=lat_idx, fail=fail, **kw)
    else:
        rec = _fly(x, sched, lat_idx=lat_idx, **kw)
    t = sched.t
    manoeuvre = _manoeuvre(scenario, rec.X[0, 0:4], sched.ref.q[0])
    info = {
        "sample_period_s": dt,
        "delay_samples": delay,
        "n_samples": int(t.size),
        "integrator": (
            f"{settings.method.name} (exponential Runge-Kutta, Cox & Matthews 2002)"
            if settings.method is not IntegrationMethod.SOLVE_IVP
            else f"scipy solve_ivp {settings.scipy_method} rtol={settings.rtol:g} "
            f"atol={settings.atol:g}"
        ),
        "integrator_steps_per_sample": integ.n_steps,
        "integrator_step_s": [seg.h for seg in segments],
        "relinearisations": integ.n_relin,
        "compiled_interval": integ.compiled,
        "compiled_plant": dyn.compiled,
        "fused_loop": fused,
        "seed": seed,
        "formulation": formulation.value,
        "gravity_gradient": scenario.gravity_gradient,
        "controller_discretisation": _discretisation(controller),
        "actuator": "wheels" if wheels is not None else "ideal",
        "duration_s": float(t[-1]),
    }
    record = dataclasses.replace(rec, manoeuvre=manoeuvre)
    result = build_result(
        record,
        sc=sc,
        plant=plant,
        cl=cl,
        actuators=actuators,
        scenario=scenario,
        controller_name=_name(controller),
        info=info,
    )
    result.info["wall_time_s"] = time.perf_counter() - wall0
    result.info["real_time_factor"] = float(t[-1]) / result.info["wall_time_s"]
    return result


@dataclass(frozen=True, kw_only=True)
class _Schedule:
    """Everything known before the run: sample times, reference, disturbances (at the
    samples and the integrator-step midpoints), hinge-drive commands."""

    t: FloatArray
    ref: ReferenceSamples
    dist_t: FloatArray  # (n+1, 3)
    dist_mid: FloatArray  # (n, n_steps, 3)
    drive_names: tuple[str, ...]
    phi_cmd: FloatArray  # (n+1, nd)
    rate_mid: FloatArray  # (n, n_steps, nd)
    rate0: dict[str, float]  # commanded rates at t = 0
    t_steps: FloatArray  # ends of the integrator steps, (n * n_steps,)


def _schedule(
    sc: Spacecraft,
    scenario: Scenario,
    integ: IntervalIntegrator | SolveIvpIntegrator,
    dt: float,
    drive_names: tuple[str, ...],
) -> _Schedule:
    n = int(np.ceil(scenario.duration / dt - 1e-9))
    t = np.arange(n + 1) * dt
    n_steps = integ.n_steps
    h = np.array([seg.h for seg in integ.segments for _ in range(seg.n)])
    ends = np.cumsum(h)
    t_mid = (t[:-1, None] + (ends - 0.5 * h)[None, :]).ravel()
    profiles = {p.hinge: p for p in scenario.hinge_profiles}
    nd = len(drive_names)
    phi_cmd = np.zeros((n + 1, nd))
    rate_mid = np.zeros((n, n_steps, nd))
    rate0 = {}
    hinges = {a.name: a for a in sc.hinged}
    for j, name in enumerate(drive_names):
        prof = profiles.get(name)
        if prof is None:  # hold the initial angle
            phi_cmd[:, j] = scenario.initial.hinge_angles.get(name, hinges[name].phi_ref)
        else:
            phi_cmd[:, j] = prof.evaluate(t)[0]
            rate_mid[:, :, j] = prof.evaluate(t_mid)[1].reshape(n, n_steps)
            rate0[name] = float(prof.evaluate(np.zeros(1))[1][0])
    return _Schedule(
        t=t,
        ref=scenario.reference.evaluate(t),
        dist_t=disturbance_torque(scenario.disturbances, t),
        dist_mid=disturbance_torque(scenario.disturbances, t_mid).reshape(n, n_steps, 3),
        drive_names=drive_names,
        phi_cmd=phi_cmd,
        rate_mid=rate_mid,
        rate0=rate0,
        t_steps=(t[:-1, None] + ends[None, :]).ravel(),
    )


def _initial_state(
    plant: NonlinearPlant,
    cl: ClosedLoopDynamics,
    scenario: Scenario,
    sched: _Schedule,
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


def _latency_index(
    t: FloatArray, t_steps: FloatArray, latency: float
) -> tuple[np.ndarray, np.ndarray, FloatArray] | None:
    """For each sample: the two attitude-history entries around ``t - latency`` and the
    interpolation weight (history: the initial state, then every integrator step)."""
    if latency <= 0.0:
        return None
    t_hist = np.concatenate([[0.0], t_steps])
    tq = np.maximum(t - latency, 0.0)
    i1 = np.clip(np.searchsorted(t_hist, tq, side="left"), 0, t_hist.size - 1)
    i0 = np.maximum(i1 - 1, 0)
    span = np.where(i1 > i0, t_hist[i1] - t_hist[i0], 1.0)
    return i0, i1, np.where(i1 > i0, (tq - t_hist[i0]) / span, 0.0)


def _fly(
    x: FloatArray,
    sched: _Schedule,
    *,
    plant: NonlinearPlant,
    cl: ClosedLoopDynamics,
    integ: IntervalIntegrator | SolveIvpIntegrator,
    controller: Controller,
    sens: SensorModel,
    lat_idx: tuple[np.ndarray, np.ndarray, FloatArray] | None,
    actuators: ActuatorSet,
    settings: IntegratorSettings,
    meas_names: tuple[str, ...],
    progress: Callable[[float], None] | None,
) -> RunRecord:
    """The per-sample loop of a closed-loop run: at each sample measure (sensor models),
    step the controller, allocate and limit the actuator commands, then integrate the
    plant over the sample with the held inputs; returns the recorded time series."""
    PL, AL = plant.layout, cl.layout
    t, ref = sched.t, sched.ref
    n = t.size - 1
    dt = float(t[1] - t[0]) if n else 0.0
    n_steps = integ.n_steps
    n_prev = sum(seg.n for seg in integ.segments if seg.which == 0)
    nwa = AL.nw
    X = np.zeros((n + 1, AL.nx))
    Y = np.zeros((n + 1, len(meas_names)))
    W_eff = np.zeros((n + 1, nwa))
    W_new = np.zeros((n + 1, nwa))
    T_dem = np.zeros((n + 1, 3))
    H_cmd = np.zeros((n + 1, PL.nh))
    tsat = np.zeros(n + 1)
    msat = np.zeros(n + 1)
    q_hist = np.zeros((1 + n * n_steps, 4)) if lat_idx is not None else None
    if q_hist is not None:
        q_hist[0] = x[0:4]
    u0, s0 = PL.u.start, PL.s.start
    wheels = actuators.wheels
    ideal = actuators.torque if isinstance(actuators.torque, IdealTorque) else None
    phi_nom = np.array([a.phi_ref for a in plant.sc.hinged], dtype=float)
    drive_idx = np.array(AL.drive_hinges, dtype=int)
    sl_tau, sl_T, sl_Mx, sl_Td = AL.tau, AL.T_bus, AL.M_extra, AL.T_ext
    sl_rate, sl_pc, sl_s, sl_h = AL.phi_c_rate, AL.phi_c, slice(s0, s0 + PL.nh), PL.wheels
    watch = np.concatenate([np.arange(s0, s0 + PL.nh), np.arange(u0, u0 + 3 + PL.nh)])
    thresholds = np.concatenate(
        [np.full(PL.nh, settings.relinearise_angle), np.full(3 + PL.nh, settings.relinearise_rate)]
    )
    rl2 = settings.rate_limit**2
    tick = max(1, n // 100)
    no_h = np.zeros(0)
    w_prev = np.zeros(nwa)
    for k in range(n + 1):
        tk = k * dt
        if lat_idx is None:
            q_del = x[0:4]
        else:
            q_del = nlerp(q_hist[lat_idx[0][k]], q_hist[lat_idx[1][k]], float(lat_idx[2][k]))
        q_meas, st_new = sens.star_tracker(k, q_del)
        w_meas = sens.gyro(k, x[u0 : u0 + 3])
        phi_meas = sens.encoder(k, x[sl_s])
        h_now = x[sl_h] if wheels is not None else no_h
        phi_nom[drive_idx] = x[sl_pc]
        y = measurement_vector(
            ref.q[k], ref.omega[k], ref.alpha[k], q_meas, w_meas, phi_meas, phi_nom, h_now
        )
        meas = Measurement(
            t=tk,
            names=meas_names,
            y=y,
            q_meas=q_meas,
            omega_meas=w_meas,
            q_ref=ref.q[k],
            hinge_angle=phi_meas,
            star_tracker_new=st_new,
        )
        torque, hinge_t = _check_command(controller.step(meas, tk), PL.nh, tk, plant, x)
        # Actuators.
        w_new = np.zeros(nwa)
        if wheels is not None:
            tau, ts_, ms_ = wheels.limit(wheels.allocate(torque, h_now), h_now)
            w_new[sl_tau] = tau
        else:
            applied, ts_ = ideal.apply(torque) if ideal is not None else (torque, False)
            ms_ = False
            w_new[sl_T] = applied
        w_new[sl_Mx] = hinge_t
        X[k], Y[k], T_dem[k], H_cmd[k], tsat[k], msat[k] = x, y, torque, hinge_t, ts_, ms_
        W_new[k] = w_new
        W_eff[k] = w_prev if n_prev else w_new
        if k == n:
            break
        # Integrate to t_{k+1}: previous command for the delay, then the new one.
        Wb = integ.W
        Wb[:n_prev] = w_prev
        Wb[n_prev:] = w_new
        Wb[:, sl_Td] = sched.dist_mid[k]
        Wb[:, sl_rate] = sched.rate_mid[k]
        xl = integ.x_lin
        if xl is None or (np.abs(x[watch] - xl[watch]) > thresholds).any():
            integ.relinearise(x, Wb[-1])
        try:
            Xs = integ.advance(x)
        except (FloatingPointError, ArithmeticError) as exc:
            raise SimulationFailure(
                f"integrator failure: {exc}", t=tk, state=_state_summary(plant, x)
            ) from None
        x_next = Xs[-1].copy()
        if not np.isfinite(x_next).all():
            raise SimulationFailure(
                NONFINITE,
                t=tk,
                state=_state_summary(plant, x),
            )
        qw, qx, qy, qz = x_next[0:4]
        x_next[0:4] /= math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
        wx, wy, wz = x_next[u0 : u0 + 3]
        if wx * wx + wy * wy + wz * wz > rl2:
            raise SimulationFailure(
                rate_message(settings.rate_limit),
                t=float(t[k + 1]),
                state=_state_summary(plant, x_next),
            )
        x_next[sl_pc] = sched.phi_cmd[k + 1]
        if q_hist is not None:
            q_hist[1 + k * n_steps : 1 + (k + 1) * n_steps] = Xs[:, 0:4]
        x = x_next
        w_prev = w_new
        if progress is not None and (k + 1) % tick == 0 and k + 1 < n:
            progress((k + 1) / n)
    if progress is not None:
        progress(1.0)
    # Disturbances and drive rates in effect at the samples (for the record).
    W_eff[:, sl_Td] = sched.dist_t
    W_eff[:n, sl_rate] = sched.rate_mid[:, 0]
    return loop_record(
        sched, sens, meas_names, X=X, Y=Y, W_eff=W_eff, W_new=W_new, T_dem=T_dem,
        H_cmd=H_cmd, tsat=tsat, msat=msat,
    )  # fmt: skip


def _check_command(
    cmd: Command, nh: int, t: float, plant: NonlinearPlant, x: FloatArray
) -> tuple[FloatArray, FloatArray]:
    torque = getattr(cmd, "torque", None)
    if not (isinstance(torque, np.ndarray) and torque.shape == (3,) and torque.dtype == float):
        torque = np.asarray(torque, dtype=float).reshape(-1) if torque is not None else None
    if torque is None or torque.size != 3 or not math.isfinite(float(torque @ torque)):
        raise SimulationFailure(
            command_message(torque),
            t=t,
            state=_state_summary(plant, x),
        )
    hinge = getattr(cmd, "hinge_torque", None)
    if hinge is None:
        return torque, np.zeros(nh)
    hinge = np.asarray(hinge, dtype=float).reshape(-1)
    if hinge.size != nh or not np.all(np.isfinite(hinge)):
        raise SimulationFailure(
            command_message(torque, hinge, nh),
            t=t,
            state=_state_summary(plant, x),
        )
    return torque, hinge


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
