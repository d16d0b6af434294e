"""What a design takes from the flight hardware (the verification engine's types).

* **Body-torque bound** per bus axis: with reaction wheels the torque demand ``T`` is
  allocated as ``tau = -A^+ T`` (:mod:`acs.hardware.actuators`), so every demand in the box
  ``|T_j| <= T_box`` stays within the wheel limit ``|tau_i| <= tau_max`` iff
  ``T_box = tau_max / max_i sum_j |A^+_ij|``; for ideal torque its clip level.
* **Wheel-momentum capacity** per bus axis, the same way from the momentum limit minus the
  largest bias momentum.
* **Hinge drives**: a drive with inner gains ``kp``, ``kd`` adds that stiffness and damping
  to the hinge (the model's own spring/damper stay), :class:`acs.design.synthesis_model.HingeDrive`.
* **Estimator sensors**: star-tracker noise, gyro angle/rate random walk and encoder noise
  for :mod:`acs.design.kalman`; the estimator needs every noise > 0.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from acs.design.errors import DesignError
from acs.design.kalman import Gyro, Sensors, StarTracker
from acs.design.synthesis_model import HingeDrive
from acs.hardware.actuators import ActuatorSet, IdealTorque, ReactionWheels
from acs.hardware.sensors import SensorSuite

FloatArray = NDArray[np.float64]

__all__ = ["estimator_sensors", "hinge_drives", "momentum_capacity", "torque_capacity"]


def _box_factor(wheels: ReactionWheels) -> float:
    Ap = np.linalg.pinv(np.asarray(wheels.axes, dtype=float))  # (n, 3)
    return float(np.max(np.sum(np.abs(Ap), axis=1)))


def torque_capacity(actuators: ActuatorSet | None) -> tuple[float, float, float] | None:
    """Per-axis body-torque bound (N m) the allocation can always realise, or ``None``
    (unlimited ideal torque)."""
    if actuators is None:
        return None
    t = actuators.torque
    if isinstance(t, ReactionWheels):
        v = t.torque_limit / _box_factor(t)
        return (v, v, v)
    if isinstance(t, IdealTorque) and t.torque_limit is not None:
        return (t.torque_limit,) * 3
    return None


def momentum_capacity(actuators: ActuatorSet | None) -> tuple[float, float, float] | None:
    """Per-axis wheel-momentum capacity (N m s) about the bias, or ``None`` (no wheels)."""
    if actuators is None or actuators.wheels is None:
        return None
    w = actuators.wheels
    bias = np.asarray(w.bias_momentum, dtype=float)
    room = w.momentum_limit - float(np.max(np.abs(bias), initial=0.0))
    v = room / _box_factor(w)
    return (v, v, v)


def wheel_axes(actuators: ActuatorSet | None) -> FloatArray | None:
    """``A`` (3, n), or ``None`` without wheels."""
    if actuators is None or actuators.wheels is None:
        return None
    return np.asarray(actuators.wheels.axes, dtype=float)


def hinge_drives(actuators: ActuatorSet | None) -> dict[str, HingeDrive]:
    """The drive loops to close on the design plant, by hinge."""
    if actuators is None:
        return {}
    return {d.hinge: HingeDrive(stiffness=d.kp, damping=d.kd) for d in actuators.drives}


def estimator_sensors(
    sensors: SensorSuite | None,
    *,
    hinges: tuple[str, ...],
    estimate_gyro_bias: bool,
    use_encoders: bool,
) -> Sensors:
    """The sensor noise models the Kalman estimator uses, from the design's sensor suite.

    Parameters
    ----------
    sensors
        The design's sensors; a star tracker with noise > 0 on every axis and a gyro with
        angle random walk > 0 are required.
    hinges
        Names of the hinges whose encoders are used (when ``use_encoders``).
    estimate_gyro_bias
        Estimate the gyro bias (then the gyro rate random walk must be > 0).
    use_encoders
        Measure the hinge angles: each encoder's 1-sigma noise is
        ``hypot(noise, resolution / sqrt(12))`` (quantisation as uniform noise).

    Returns
    -------
    Sensors
        Star tracker, gyro and encoder noises for :mod:`acs.design.kalman`.

    Raises
    ------
    DesignError
        A required sensor or noise is missing or not > 0.
    """
    st = sensors.star_tracker if sensors is not None else None
    gy = sensors.gyro if sensors is not None else None
    if st is None or not np.all(np.asarray(st.noise) > 0):
        raise DesignError(
            "the Kalman estimator needs a star tracker with noise_arcsec > 0 on every axis "
            "([sensors.star_tracker] of the design file)"
        )
    if gy is None or not gy.arw > 0:
        raise DesignError(
            "the Kalman estimator needs a gyro with arw_deg_per_rt_h > 0 ([sensors.gyro])"
        )
    if estimate_gyro_bias and not gy.rrw > 0:
        raise DesignError(
            "estimate_gyro_bias needs a gyro rate random walk rrw_deg_per_h_per_rt_h > 0"
        )
    enc: dict[str, float] = {}
    if use_encoders:
        e = sensors.encoder if sensors is not None else None
        if e is None:
            raise DesignError("use_encoders needs a [sensors.encoder] table")
        # quantisation as uniform noise: resolution / sqrt(12)
        sigma = math.hypot(e.noise, e.resolution / math.sqrt(12.0))
        if not sigma > 0:
            raise DesignError("use_encoders needs encoder noise_deg or resolution_deg > 0")
        enc = {h: sigma for h in hinges}
    noise = np.asarray(st.noise, dtype=float)
    return Sensors(
        star_tracker=StarTracker(noise=(float(noise[0]), float(noise[1]), float(noise[2]))),
        gyro=Gyro(arw=float(gy.arw), rrw=float(gy.rrw), estimate_bias=estimate_gyro_bias),
        encoders=enc,
    )
