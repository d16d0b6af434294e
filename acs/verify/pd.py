"""A simple PD attitude law (the test controller of the verification engine).

``T = -Kp theta - Kd omega (+ J alpha_ref)`` with ``Kp = J omega_n^2``, ``Kd = 2 zeta omega_n J``
(decoupled by the inertia ``J``): every rigid-body axis gets the natural frequency
``omega_n = 2 pi bandwidth_hz`` and damping ``zeta``. Static (no controller states), so it
is its own discretisation. The design families (PD with notches, LQG, MPC) live in the design
package; this one only exercises the simulator.
"""

from __future__ import annotations

import control as ct
import numpy as np

from acs.errors import AcsInputError
from acs.hardware.controller import (
    ALPHA_REF_NAMES,
    OMEGA_NAMES,
    THETA_NAMES,
    TORQUE_NAMES,
    FloatArray,
    LinearController,
)


def pd_gains(
    J: FloatArray, *, bandwidth_hz: float, damping: float
) -> tuple[FloatArray, FloatArray]:
    """``(Kp, Kd)`` (3 x 3) for inertia ``J`` (kg m^2)."""
    if not np.isfinite(bandwidth_hz) or bandwidth_hz <= 0.0:
        raise AcsInputError(f"bandwidth_hz must be > 0, got {bandwidth_hz}")
    if not np.isfinite(damping) or damping <= 0.0:
        raise AcsInputError(f"damping must be > 0, got {damping}")
    wn = 2.0 * np.pi * bandwidth_hz
    J = np.asarray(J, dtype=float)
    return wn**2 * J, 2.0 * damping * wn * J


def pd_controller(
    J: FloatArray,
    *,
    bandwidth_hz: float,
    damping: float,
    dt: float,
    feedforward: bool = False,
    name: str = "pd",
) -> LinearController:
    """The PD law as a :class:`LinearController` (inputs ``theta_*, omega_*`` and, with
    ``feedforward``, ``alpha_ref_*``; outputs ``T_x, T_y, T_z``)."""
    if not np.isfinite(dt) or dt <= 0.0:
        raise AcsInputError(f"controller {name!r}: sample period must be > 0 s, got {dt}")
    Kp, Kd = pd_gains(J, bandwidth_hz=bandwidth_hz, damping=damping)
    D = np.hstack([-Kp, -Kd])
    inputs = list(THETA_NAMES + OMEGA_NAMES)
    if feedforward:
        D = np.hstack([D, np.asarray(J, dtype=float)])
        inputs += list(ALPHA_REF_NAMES)
    sys = ct.ss(
        np.zeros((0, 0)),
        np.zeros((0, D.shape[1])),
        np.zeros((3, 0)),
        D,
        dt=float(dt),
        inputs=inputs,
        outputs=list(TORQUE_NAMES),
        name=name,
    )
    return LinearController(sys, name=name)
