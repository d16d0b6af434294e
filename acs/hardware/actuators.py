"""Actuator models: ideal body torque, reaction wheels, solar-array drive (pure numerics).

Reaction wheels
    ``n`` wheels with unit spin axes ``a_i`` (bus axes, columns of ``A``) and spin inertias
    ``J_i``. The plant (:class:`acs.model.nonlinear.WheelSet`) carries each wheel's absolute
    spin momentum ``h_i`` as a state with ``h_i' = tau_i`` and applies the reaction
    ``-A tau - omega x A h`` to the bus; the wheel speed relative to the bus is
    ``Omega_i = h_i / J_i - a_i . omega``.

    At each controller sample the body-torque demand ``T`` is allocated to motor torques
    ``tau_cmd = -A^+ T + N k_null (h_bias - h)`` (``A^+`` the pseudo-inverse, ``N = I - A^+ A``
    the null-space projector: a momentum-management term that drives the wheels towards the
    bias momenta without disturbing the bus), then limited:

    * torque limit ``|tau_i| <= tau_max``: the whole vector is scaled down (direction kept);
    * momentum limit ``|h_i| <= h_max``: a wheel at its limit gets no torque that would push
      it further (the wheel electronics' speed limiter).

    Both events are recorded as saturation. Between samples the motor torque is held and the
    bearing friction ``tau_f = c_v Omega + c_c tanh(Omega / Omega_c)`` (viscous + Coulomb,
    smoothed over ``Omega_c``) acts inside the integrated dynamics, so it follows the wheel
    speed continuously: the wheel sees ``tau = tau_motor - tau_f``.

Solar-array drive (per hinge)
    A continuous inner loop, integrated with the plant:
    ``M_e = clip(kp (phi_c - phi) + kd (phi_c' - phi') + k_s (phi_c - phi_ref) + c_d phi_c'
    + M_extra, +-M_max)`` where ``phi_c(t)`` is the commanded angle, ``k_s, c_d`` the hinge
    spring and damper of the model (the drive moves their neutral point along the command;
    they stay in the plant unchanged and unbounded) and ``M_extra`` any hinge torque the
    attitude controller commands.

Ideal torque
    The body-torque demand is applied as is (optionally clipped per axis).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from acs.errors import AcsInputError
from acs.model.attitude import FloatArray
from acs.model.nonlinear import WheelSet


def pyramid_axes(n: int = 4, *, beta: float = np.deg2rad(54.7356)) -> FloatArray:
    """Spin axes (3 x n) of ``n`` wheels in a pyramid about bus ``+z``, each tilted ``beta``
    (rad) from the ``z`` axis, equally spaced in azimuth from ``+x`` (default: the classic
    4-wheel pyramid with equal capacity about every axis)."""
    if n < 3:
        raise AcsInputError(f"a wheel pyramid needs at least 3 wheels, got {n}")
    az = 2.0 * np.pi * np.arange(n) / n
    return np.stack(
        [np.sin(beta) * np.cos(az), np.sin(beta) * np.sin(az), np.full(n, np.cos(beta))]
    )


@dataclass(frozen=True, kw_only=True)
class IdealTorque:
    """Ideal body torque; ``torque_limit`` (N m, per axis) clips, ``None`` = unlimited."""

    torque_limit: float | None = None

    def __post_init__(self) -> None:
        if self.torque_limit is not None and not self.torque_limit > 0.0:
            raise AcsInputError(f"torque_limit must be > 0 N m, got {self.torque_limit}")

    def apply(self, demand: FloatArray) -> tuple[FloatArray, bool]:
        """``(applied torque, saturated?)``."""
        if self.torque_limit is None:
            return demand, False
        applied = np.clip(demand, -self.torque_limit, self.torque_limit)
        return applied, bool(np.any(applied != demand))


@dataclass(frozen=True, kw_only=True)
class ReactionWheels:
    """A set of ``n`` reaction wheels: spin axes, inertias, limits, friction and the
    null-space momentum management that allocates a body-torque demand to motor torques
    (allocation, limiting and friction law in the module docstring). SI: N m, N m s,
    kg m^2, rad/s.

    Attributes
    ----------
    axes : (3, n) unit spin axes, bus axes.
    J_spin : (n,) spin-axis inertias.
    torque_limit : motor torque limit per wheel.
    momentum_limit : spin-momentum limit per wheel (``speed_limit * J_spin``).
    viscous : viscous friction coefficient (N m s/rad).
    coulomb : Coulomb friction torque (N m).
    coulomb_speed : smoothing speed ``Omega_c`` of the Coulomb term (rad/s).
    null_gain : momentum-management gain in the null space (1/s); 0 = off.
    bias_momentum : (n,) momenta the null-space term drives towards.
    """

    axes: FloatArray
    J_spin: FloatArray
    torque_limit: float
    momentum_limit: float
    viscous: float = 0.0
    coulomb: float = 0.0
    coulomb_speed: float = 0.5
    null_gain: float = 0.0
    bias_momentum: FloatArray | None = None
    _pinv: FloatArray = field(init=False, repr=False)
    _null: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        ws = WheelSet(axes=np.asarray(self.axes, float), J_spin=np.asarray(self.J_spin, float))
        object.__setattr__(self, "axes", ws.axes)
        object.__setattr__(self, "J_spin", ws.J_spin)
        for key in ("torque_limit", "momentum_limit", "coulomb_speed"):
            v = float(getattr(self, key))
            if not np.isfinite(v) or v <= 0.0:
                raise AcsInputError(f"wheels: {key} must be > 0, got {v}")
        for key in ("viscous", "coulomb", "null_gain"):
            v = float(getattr(self, key))
            if not np.isfinite(v) or v < 0.0:
                raise AcsInputError(f"wheels: {key} must be >= 0, got {v}")
        if np.linalg.matrix_rank(ws.axes, tol=1e-6) < 3:
            raise AcsInputError("wheels: the spin axes must span 3-D space")
        bias = (
            np.zeros(ws.n)
            if self.bias_momentum is None
            else np.asarray(self.bias_momentum, float).reshape(-1)
        )
        if bias.size != ws.n:
            raise AcsInputError(f"wheels: bias_momentum needs {ws.n} values, got {bias.size}")
        object.__setattr__(self, "bias_momentum", bias)
        pinv = np.linalg.pinv(ws.axes)
        object.__setattr__(self, "_pinv", pinv)
        object.__setattr__(self, "_null", np.eye(ws.n) - pinv @ ws.axes)

    @property
    def n(self) -> int:
        return int(self.J_spin.size)

    def wheel_set(self) -> WheelSet:
        return WheelSet(axes=self.axes, J_spin=self.J_spin)

    def allocate(self, demand: FloatArray, h: FloatArray) -> FloatArray:
        """Unlimited motor torques for a body-torque demand (pseudo-inverse + null space)."""
        tau = -self._pinv @ demand
        if self.null_gain:
            tau = tau + self._null @ (self.null_gain * (self.bias_momentum - h))
        return tau

    def limit(self, tau: FloatArray, h: FloatArray) -> tuple[FloatArray, bool, bool]:
        """``(tau_limited, torque_saturated, momentum_saturated)``."""
        tl = tau.tolist()  # a handful of wheels: scalar code is the fast path
        peak = max(abs(v) for v in tl)
        torque_sat = peak > self.torque_limit
        if torque_sat:
            scale = self.torque_limit / peak
            tl = [v * scale for v in tl]
        h_max = self.momentum_limit
        momentum_sat = False
        for i, hi in enumerate(h.tolist()):
            if abs(hi) >= h_max and tl[i] * hi > 0.0:
                tl[i] = 0.0
                momentum_sat = True
        return np.array(tl), torque_sat, momentum_sat

    def speed(self, h: FloatArray, omega: FloatArray) -> FloatArray:
        """Wheel speeds relative to the bus (rad/s), broadcasting ``h (..., n)``,
        ``omega (..., 3)``."""
        return h / self.J_spin - omega @ self.axes


@dataclass(frozen=True, kw_only=True)
class SolarArrayDrive:
    """The drive of the hinge ``hinge``: a continuous inner loop with gains ``kp`` (N m/rad)
    and ``kd`` (N m s/rad) on the commanded angle, clipped to ``torque_limit`` (N m); the
    drive law is in the module docstring."""

    hinge: str
    torque_limit: float
    kp: float = 0.0
    kd: float = 0.0

    def __post_init__(self) -> None:
        if not np.isfinite(self.torque_limit) or self.torque_limit <= 0.0:
            raise AcsInputError(
                f"drive {self.hinge!r}: torque_limit must be > 0 N m, got {self.torque_limit}"
            )
        for key in ("kp", "kd"):
            v = float(getattr(self, key))
            if not np.isfinite(v) or v < 0.0:
                raise AcsInputError(f"drive {self.hinge!r}: {key} must be >= 0, got {v}")


@dataclass(frozen=True, kw_only=True)
class ActuatorSet:
    """The actuators of a run: body torque by ``IdealTorque`` or ``ReactionWheels``, plus any
    hinge drives (one per hinge at most)."""

    torque: IdealTorque | ReactionWheels = field(default_factory=IdealTorque)
    drives: tuple[SolarArrayDrive, ...] = ()

    def __post_init__(self) -> None:
        names = [d.hinge for d in self.drives]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise AcsInputError(f"more than one drive for hinge(s) {dup}")

    @property
    def wheels(self) -> ReactionWheels | None:
        return self.torque if isinstance(self.torque, ReactionWheels) else None

    def drive(self, hinge: str) -> SolarArrayDrive | None:
        for d in self.drives:
            if d.hinge == hinge:
                return d
        return None
