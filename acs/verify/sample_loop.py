"""The per-sample loop of :func:`acs.verify.simulator.simulate_closed_loop`: at every sample
measure, control, actuate, integrate (Python per sample, casadi per interval). Linear
controllers fly the same loop fused (:mod:`acs.verify.fused`, same results to round-off)."""

from __future__ import annotations

import math

import numpy as np

from acs.hardware.actuators import IdealTorque
from acs.hardware.controller import Command, Measurement
from acs.model.attitude import FloatArray, nlerp
from acs.model.nonlinear import NonlinearPlant
from acs.verify.failure import (
    NONFINITE,
    SimulationFailure,
    command_message,
    rate_message,
    state_summary,
)
from acs.verify.measurement import measurement_vector
from acs.verify.record import RunRecord, loop_record
from acs.verify.schedule import LoopSetup, Schedule

__all__ = ["check_command", "fly_per_sample"]


class _Arrays:
    """What the loop records, one row per sample."""

    def __init__(self, n: int, nx: int, nm: int, nw: int, nh: int) -> None:
        self.X = np.zeros((n + 1, nx))
        self.Y = np.zeros((n + 1, nm))
        self.W_eff = np.zeros((n + 1, nw))
        self.W_new = np.zeros((n + 1, nw))
        self.T_dem = np.zeros((n + 1, 3))
        self.H_cmd = np.zeros((n + 1, nh))
        self.tsat = np.zeros(n + 1)
        self.msat = np.zeros(n + 1)

    def record(self, sched: Schedule, setup: LoopSetup) -> RunRecord:
        return loop_record(
            sched, setup.sens, setup.meas_names, X=self.X, Y=self.Y, W_eff=self.W_eff,
            W_new=self.W_new, T_dem=self.T_dem, H_cmd=self.H_cmd, tsat=self.tsat, msat=self.msat,
        )  # fmt: skip


class _Step:
    """One sample's work (measure, actuate, integrate) with the loop's constants bound."""

    def __init__(self, sched: Schedule, setup: LoopSetup) -> None:
        plant, cl, s = setup.plant, setup.cl, setup.settings
        PL, AL = plant.layout, cl.layout
        self.sched, self.setup, self.plant = sched, setup, plant
        self.n_prev = sum(seg.n for seg in setup.integ.segments if seg.which == 0)
        self.u0, s0 = PL.u.start, PL.s.start
        self.wheels = setup.actuators.wheels
        torque = setup.actuators.torque
        self.ideal = torque if isinstance(torque, IdealTorque) else None
        self.phi_nom = np.array([a.phi_ref for a in plant.sc.hinged], dtype=float)
        self.drive_idx = np.array(AL.drive_hinges, dtype=int)
        self.sl_tau, self.sl_T, self.sl_Mx, self.sl_Td = AL.tau, AL.T_bus, AL.M_extra, AL.T_ext
        self.sl_rate, self.sl_pc = AL.phi_c_rate, AL.phi_c
        self.sl_s, self.sl_h = slice(s0, s0 + PL.nh), PL.wheels
        self.watch = np.concatenate(
            [np.arange(s0, s0 + PL.nh), np.arange(self.u0, self.u0 + 3 + PL.nh)]
        )
        self.thresholds = np.concatenate(
            [np.full(PL.nh, s.relinearise_angle), np.full(3 + PL.nh, s.relinearise_rate)]
        )
        self.rl2 = s.rate_limit**2
        self.nh, self.nwa = PL.nh, AL.nw
        self.no_h = np.zeros(0)

    def measure(self, k: int, tk: float, x: FloatArray, q_del: FloatArray) -> Measurement:
        """The measurement at sample ``k`` (``q_del``: the attitude the star tracker sees)."""
        sens, ref = self.setup.sens, self.sched.ref
        q_meas, st_new = sens.star_tracker(k, q_del)
        w_meas = sens.gyro(k, x[self.u0 : self.u0 + 3])
        phi_meas = sens.encoder(k, x[self.sl_s])
        h_now = x[self.sl_h] if self.wheels is not None else self.no_h
        self.phi_nom[self.drive_idx] = x[self.sl_pc]
        y = measurement_vector(
            ref.q[k], ref.omega[k], ref.alpha[k], q_meas, w_meas, phi_meas, self.phi_nom, h_now
        )
        return Measurement(
            t=tk,
            names=self.setup.meas_names,
            y=y,
            q_meas=q_meas,
            omega_meas=w_meas,
            q_ref=ref.q[k],
            hinge_angle=phi_meas,
            star_tracker_new=st_new,
        )

    def actuate(
        self, torque: FloatArray, hinge_t: FloatArray, x: FloatArray
    ) -> tuple[FloatArray, bool, bool]:
        """``(plant inputs, torque saturated, momentum saturated)`` of a command."""
        w_new = np.zeros(self.nwa)
        wheels = self.wheels
        if wheels is not None:
            h_now = x[self.sl_h]
            tau, ts_, ms_ = wheels.limit(wheels.allocate(torque, h_now), h_now)
            w_new[self.sl_tau] = tau
        else:
            applied, ts_ = self.ideal.apply(torque) if self.ideal is not None else (torque, False)
            ms_ = False
            w_new[self.sl_T] = applied
        w_new[self.sl_Mx] = hinge_t
        return w_new, ts_, ms_

    def advance(
        self, k: int, tk: float, x: FloatArray, w_prev: FloatArray, w_new: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """Integrate to ``t_{k+1}``: the previous command for the delay, then the new one;
        ``(x_{k+1}, the states at every integrator step)``."""
        integ, sched, n_prev = self.setup.integ, self.sched, self.n_prev
        Wb = integ.W
        Wb[:n_prev] = w_prev
        Wb[n_prev:] = w_new
        Wb[:, self.sl_Td] = sched.dist_mid[k]
        Wb[:, self.sl_rate] = sched.rate_mid[k]
        xl = integ.x_lin
        if xl is None or (np.abs(x[self.watch] - xl[self.watch]) > self.thresholds).any():
            integ.relinearise(x, Wb[-1])
        try:
            Xs = integ.advance(x)
        except (FloatingPointError, ArithmeticError) as exc:
            raise self._failure(f"integrator failure: {exc}", tk, x) from None
        x_next = Xs[-1].copy()
        if not np.isfinite(x_next).all():
            raise self._failure(NONFINITE, tk, x)
        qw, qx, qy, qz = x_next[0:4]
        x_next[0:4] /= math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
        wx, wy, wz = x_next[self.u0 : self.u0 + 3]
        if wx * wx + wy * wy + wz * wz > self.rl2:
            rate_limit = self.setup.settings.rate_limit
            raise self._failure(rate_message(rate_limit), float(sched.t[k + 1]), x_next)
        x_next[self.sl_pc] = sched.phi_cmd[k + 1]
        return x_next, Xs

    def _failure(self, msg: str, t: float, x: FloatArray) -> SimulationFailure:
        return SimulationFailure(msg, t=t, state=state_summary(self.plant, x))


def fly_per_sample(x: FloatArray, sched: Schedule, setup: LoopSetup) -> RunRecord:
    """Fly the run sample by sample from the augmented state ``x``: measure, step the
    controller, actuate, integrate one interval; returns the recorded run."""
    t = sched.t
    n = t.size - 1
    dt = float(t[1] - t[0]) if n else 0.0
    n_steps = setup.integ.n_steps
    lat_idx, progress = setup.lat_idx, setup.progress
    step = _Step(sched, setup)
    PL = setup.plant.layout
    rec = _Arrays(n, x.size, len(setup.meas_names), step.nwa, PL.nh)
    q_hist = np.zeros((1 + n * n_steps, 4)) if lat_idx is not None else None
    if q_hist is not None:
        q_hist[0] = x[0:4]
    tick = max(1, n // 100)
    w_prev = np.zeros(step.nwa)
    for k in range(n + 1):
        tk = k * dt
        if lat_idx is None:
            q_del = x[0:4]
        else:
            q_del = nlerp(q_hist[lat_idx[0][k]], q_hist[lat_idx[1][k]], float(lat_idx[2][k]))
        meas = step.measure(k, tk, x, q_del)
        cmd = setup.controller.step(meas, tk)
        torque, hinge_t = check_command(cmd, PL.nh, tk, setup.plant, x)
        w_new, ts_, ms_ = step.actuate(torque, hinge_t, x)
        rec.X[k], rec.Y[k], rec.T_dem[k], rec.H_cmd[k] = x, meas.y, torque, hinge_t
        rec.tsat[k], rec.msat[k] = ts_, ms_
        rec.W_new[k] = w_new
        rec.W_eff[k] = w_prev if step.n_prev else w_new
        if k == n:
            break
        x_next, Xs = step.advance(k, tk, x, w_prev, w_new)
        if q_hist is not None:
            q_hist[1 + k * n_steps : 1 + (k + 1) * n_steps] = Xs[:, 0:4]
        x = x_next
        w_prev = w_new
        if progress is not None and (k + 1) % tick == 0 and k + 1 < n:
            progress((k + 1) / n)
    if progress is not None:
        progress(1.0)
    # Disturbances and drive rates in effect at the samples (for the record).
    rec.W_eff[:, step.sl_Td] = sched.dist_t
    rec.W_eff[:n, step.sl_rate] = sched.rate_mid[:, 0]
    return rec.record(sched, setup)


def check_command(
    cmd: Command, nh: int, t: float, plant: NonlinearPlant, x: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """``(torque (3,), hinge torque (nh,))`` of a controller's command, or
    :class:`SimulationFailure` when either is missing, misshapen or not finite."""
    torque = getattr(cmd, "torque", None)
    if not (isinstance(torque, np.ndarray) and torque.shape == (3,) and torque.dtype == float):
        torque = np.asarray(torque, dtype=float).reshape(-1) if torque is not None else None
    if torque is None or torque.size != 3 or not math.isfinite(float(torque @ torque)):
        raise SimulationFailure(command_message(torque), t=t, state=state_summary(plant, x))
    hinge = getattr(cmd, "hinge_torque", None)
    if hinge is None:
        return torque, np.zeros(nh)
    hinge = np.asarray(hinge, dtype=float).reshape(-1)
    if hinge.size != nh or not np.all(np.isfinite(hinge)):
        raise SimulationFailure(
            command_message(torque, hinge, nh), t=t, state=state_summary(plant, x)
        )
    return torque, hinge
