"""Everything a sample loop knows before it starts: the :class:`Schedule` (sample times,
reference, disturbances, hinge-drive commands), the star-tracker latency index, and the
:class:`LoopSetup` both loops fly with (:func:`acs.verify.sample_loop.fly_per_sample`,
:func:`acs.verify.fused.fly_fused`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from acs.hardware.actuators import ActuatorSet
from acs.hardware.controller import Controller
from acs.hardware.sensors import SensorModel
from acs.model.attitude import FloatArray
from acs.model.nonlinear import NonlinearPlant
from acs.model.spec import Spacecraft
from acs.sim.integrator import IntervalIntegrator, SolveIvpIntegrator
from acs.verify.dynamics import ClosedLoopDynamics
from acs.verify.reference import ReferenceSamples, disturbance_torque
from acs.verify.scenario import IntegratorSettings, Scenario

__all__ = ["LatencyIndex", "LoopSetup", "Schedule", "latency_index", "make_schedule"]

#: per sample: the two attitude-history entries around ``t - latency`` and the weight
LatencyIndex = tuple[np.ndarray, np.ndarray, FloatArray]


@dataclass(frozen=True, kw_only=True)
class LoopSetup:
    """What a sample loop flies with: the plant and its closed-loop dynamics, the
    integrator, the controller, the sensors (with the latency index, ``None`` without
    latency), the actuators, the integrator settings, the measurement names and the
    progress callback."""

    plant: NonlinearPlant
    cl: ClosedLoopDynamics
    integ: IntervalIntegrator | SolveIvpIntegrator
    controller: Controller
    sens: SensorModel
    lat_idx: LatencyIndex | None
    actuators: ActuatorSet
    settings: IntegratorSettings
    meas_names: tuple[str, ...]
    progress: Callable[[float], None] | None = None


@dataclass(frozen=True, kw_only=True)
class Schedule:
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


def make_schedule(
    sc: Spacecraft,
    scenario: Scenario,
    integ: IntervalIntegrator | SolveIvpIntegrator,
    dt: float,
    drive_names: tuple[str, ...],
) -> Schedule:
    """The :class:`Schedule` of ``scenario`` sampled every ``dt`` with ``integ``'s steps;
    ``drive_names``: the driven hinges (in the closed loop's order)."""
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
    return Schedule(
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


def latency_index(t: FloatArray, t_steps: FloatArray, latency: float) -> LatencyIndex | None:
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
