"""What a sample loop records at every sample (per-sample and fused loops alike)."""

from __future__ import annotations

from dataclasses import dataclass

from acs.model.attitude import FloatArray

__all__ = ["RunRecord", "loop_record"]


@dataclass(frozen=True, kw_only=True)
class RunRecord:
    """What the loop recorded at every sample (module :mod:`acs.verify.simulator`)."""

    t: FloatArray
    dt: float
    X: FloatArray  # augmented states
    Y: FloatArray  # measurement vectors
    W_eff: FloatArray  # inputs in effect just after t_k (disturbance at t_k)
    W_new: FloatArray  # inputs computed at t_k (applied after the delay)
    T_dem: FloatArray
    H_cmd: FloatArray
    tsat: FloatArray
    msat: FloatArray
    gyro_bias: FloatArray
    q_ref: FloatArray
    omega_ref: FloatArray
    meas_names: tuple[str, ...]
    phi_cmd: FloatArray
    drive_names: tuple[str, ...]
    manoeuvre: tuple[float, FloatArray | None, float]


def loop_record(sched, sens, meas_names: tuple[str, ...], **arrays: FloatArray) -> RunRecord:  # noqa: ANN001
    """The :class:`RunRecord` of a sample loop: its arrays (``X, Y, W_eff, W_new, T_dem,
    H_cmd, tsat, msat``) with what the schedule and the sensors already know."""
    t = sched.t
    n = t.size - 1
    return RunRecord(
        t=t,
        dt=float(t[1] - t[0]) if n else 0.0,
        gyro_bias=sens.gyro_biases(n + 1),
        q_ref=sched.ref.q,
        omega_ref=sched.ref.omega,
        meas_names=meas_names,
        phi_cmd=sched.phi_cmd,
        drive_names=sched.drive_names,
        manoeuvre=(0.0, None, 0.0),
        **arrays,
    )
