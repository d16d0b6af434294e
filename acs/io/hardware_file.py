"""The ``[actuators]`` and ``[sensors]`` tables of scenario files (also read by design files).

:func:`parse_actuators` reads ``[actuators]`` (``torque = 'ideal' | 'wheels'``,
``[actuators.ideal]``, ``[actuators.wheels]``, ``[actuators.drive.<hinge>]``) into an
:class:`acs.hardware.actuators.ActuatorSet`; :func:`parse_sensors` reads ``[sensors]``
(``[sensors.star_tracker]``, ``[sensors.gyro]``, ``[sensors.encoder]``) into an
:class:`acs.hardware.sensors.SensorSuite`. Format: ``docs/verification.md``; units in the field
names are converted to SI. Errors are :class:`acs.errors.ModelError` from the
:class:`~acs.io.toml_schema.Table` readers; the scenario and design loaders relocate them.
"""

from __future__ import annotations

import numpy as np

from acs.hardware.actuators import (
    ActuatorSet,
    IdealTorque,
    ReactionWheels,
    SolarArrayDrive,
    pyramid_axes,
)
from acs.hardware.sensors import ARCSEC, Gyro, HingeEncoder, SensorSuite, StarTracker
from acs.io.toml_schema import MISSING, Table, show

__all__ = ["parse_actuators", "parse_sensors"]

DEG = np.pi / 180.0
RPM = 2.0 * np.pi / 60.0


def _sub(t: Table, key: str) -> Table:
    return t.table(key)


def _vec_or_scalar(
    t: Table, key: str, scale: float, default: object = MISSING, nonneg: bool = True
) -> np.ndarray:
    if key not in t.data:
        if default is MISSING:
            raise t.error(f"missing required key {t.name(key)!r}")
        return np.asarray(default, dtype=float)
    v = t.data[key]
    if isinstance(v, list):
        arr = t.array(key, (3,))
    else:
        arr = np.full(3, t.number(key, nonnegative=nonneg))
    if nonneg and np.any(arr < 0):
        raise t.error(f"{t.name(key)} must be >= 0, got {show(arr)}")
    return arr * scale


def parse_actuators(t: Table) -> ActuatorSet:
    """An ``[actuators]`` table (scenario-file format) -> :class:`ActuatorSet` (also read by
    design files, so both mean the same)."""
    t.check_keys(("torque", "ideal", "wheels", "drive"))
    kind = t.string(
        "torque", default="wheels" if t.has("wheels") else "ideal", choices=("ideal", "wheels")
    )
    if kind == "wheels" and not t.has("wheels"):
        raise t.error("torque = 'wheels' needs an [actuators.wheels] table")
    if kind == "ideal" and t.has("wheels"):
        raise t.error("torque = 'ideal' but an [actuators.wheels] table is given; remove one")
    if kind == "ideal":
        lim = None
        if t.has("ideal"):
            it = _sub(t, "ideal")
            it.check_keys(("torque_limit_Nm",))
            lim = it.number("torque_limit_Nm", positive=True) if it.has("torque_limit_Nm") else None
        torque: IdealTorque | ReactionWheels = IdealTorque(torque_limit=lim)
    else:
        torque = _wheels(_sub(t, "wheels"))
    drives = []
    if t.has("drive"):
        dt_ = _sub(t, "drive")
        for h in dt_.data:
            d = dt_.table(h)
            d.check_keys(
                ("torque_limit_Nm", "kp_Nm_per_rad", "kd_Nms_per_rad"),
                required=("torque_limit_Nm",),
            )
            drives.append(
                SolarArrayDrive(
                    hinge=h,
                    torque_limit=d.number("torque_limit_Nm", positive=True),
                    kp=d.number("kp_Nm_per_rad", default=0.0, nonnegative=True),
                    kd=d.number("kd_Nms_per_rad", default=0.0, nonnegative=True),
                )
            )
    return ActuatorSet(torque=torque, drives=tuple(drives))


def _wheels(t: Table) -> ReactionWheels:
    t.check_keys(
        (
            "layout",
            "count",
            "pyramid_angle_deg",
            "axes",
            "spin_inertia_kgm2",
            "torque_limit_Nm",
            "momentum_limit_Nms",
            "max_speed_rpm",
            "viscous_Nms_per_rad",
            "coulomb_Nm",
            "coulomb_speed_rad_s",
            "null_space_gain_per_s",
            "bias_momentum_Nms",
        ),
        required=("spin_inertia_kgm2", "torque_limit_Nm"),
    )
    layout = t.string("layout", default="pyramid", choices=("orthogonal", "pyramid", "custom"))
    if layout == "orthogonal":
        axes = np.eye(3)
    elif layout == "pyramid":
        axes = pyramid_axes(
            t.integer("count", default=4, low=3, high=12),
            beta=t.number("pyramid_angle_deg", default=54.7356) * DEG,
        )
    else:
        if not t.has("axes"):
            raise t.error("layout = 'custom' needs axes = [[x, y, z], ...]")
        axes = t.array("axes", (None, 3)).T
    for key in ("count", "pyramid_angle_deg"):
        if t.has(key) and layout != "pyramid":
            raise t.error(f"{t.name(key)} applies to layout = 'pyramid' only")
    if t.has("axes") and layout != "custom":
        raise t.error("axes applies to layout = 'custom' only")
    n = axes.shape[1]
    J = t.data["spin_inertia_kgm2"]
    J_spin = (
        t.array("spin_inertia_kgm2", (n,))
        if isinstance(J, list)
        else np.full(n, t.number("spin_inertia_kgm2", positive=True))
    )
    if np.any(J_spin <= 0):
        raise t.error(f"spin_inertia_kgm2 must be > 0, got {show(J_spin)}")
    key = t.exactly_one(("momentum_limit_Nms", "max_speed_rpm"))
    if key == "momentum_limit_Nms":
        h_max = t.number(key, positive=True)
    else:
        h_max = float(t.number(key, positive=True) * RPM * np.min(J_spin))
    bias = t.array("bias_momentum_Nms", (n,)) if t.has("bias_momentum_Nms") else None
    if bias is not None and np.any(np.abs(bias) >= h_max):
        raise t.error(
            f"bias_momentum_Nms must be within the momentum limit {h_max:g}, got {show(bias)}"
        )
    return ReactionWheels(
        axes=axes,
        J_spin=J_spin,
        torque_limit=t.number("torque_limit_Nm", positive=True),
        momentum_limit=h_max,
        viscous=t.number("viscous_Nms_per_rad", default=0.0, nonnegative=True),
        coulomb=t.number("coulomb_Nm", default=0.0, nonnegative=True),
        coulomb_speed=t.number("coulomb_speed_rad_s", default=0.5, positive=True),
        null_gain=t.number("null_space_gain_per_s", default=0.0, nonnegative=True),
        bias_momentum=bias,
    )


def parse_sensors(t: Table) -> SensorSuite:
    """A ``[sensors]`` table (scenario-file format) -> :class:`SensorSuite`."""
    t.check_keys(("star_tracker", "gyro", "encoder"))
    st = gy = enc = None
    if t.has("star_tracker"):
        s = _sub(t, "star_tracker")
        s.check_keys(("noise_arcsec", "rate_hz", "latency_s"))
        st = StarTracker(
            noise=_vec_or_scalar(s, "noise_arcsec", ARCSEC, default=np.zeros(3)),
            rate_hz=s.number("rate_hz", positive=True) if s.has("rate_hz") else None,
            latency=s.number("latency_s", default=0.0, nonnegative=True),
        )
    if t.has("gyro"):
        g = _sub(t, "gyro")
        g.check_keys(
            ("arw_deg_per_rt_h", "rrw_deg_per_h_per_rt_h", "bias_deg_h", "scale_factor_ppm")
        )
        gy = Gyro(
            arw=g.number("arw_deg_per_rt_h", default=0.0, nonnegative=True) * DEG / 60.0,
            rrw=g.number("rrw_deg_per_h_per_rt_h", default=0.0, nonnegative=True)
            * DEG
            / 3600.0
            / 60.0,
            bias=_vec_or_scalar(g, "bias_deg_h", DEG / 3600.0, default=np.zeros(3), nonneg=False),
            scale_factor=_vec_or_scalar(
                g, "scale_factor_ppm", 1e-6, default=np.zeros(3), nonneg=False
            ),
        )
    if t.has("encoder"):
        e = _sub(t, "encoder")
        e.check_keys(("resolution_deg", "noise_deg"))
        enc = HingeEncoder(
            resolution=e.number("resolution_deg", default=0.0, nonnegative=True) * DEG,
            noise=e.number("noise_deg", default=0.0, nonnegative=True) * DEG,
        )
    return SensorSuite(star_tracker=st, gyro=gy, encoder=enc)
