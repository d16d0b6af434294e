"""Steady-state Kalman estimator of the sampled truncated plant from the modelled sensors.

Sensors (bus axes, SI units; the controller interface's signals):

* star tracker: ``theta_* + v_st``, white, ``sigma_st`` per axis (rad);
* gyro: ``omega_* + b + v_g``, angle random walk ``N`` (rad/s^0.5) sampled at ``dt`` gives
  ``sigma_g = N / sqrt(dt)``; the bias ``b`` is a random walk with rate random walk ``K``
  (rad/s^1.5), ``b+ = b + w_b``, ``var(w_b) = K^2 dt``, estimated when asked;
* hinge encoders (optional): ``<hinge>_phi + v_e``.

Process noise: the disturbance torque, held over each sample, ``sigma_T`` per axis (N m),
entering through ``Gd``; optionally a modal forcing ``sigma_q`` on every modal acceleration
(a robustness knob: it keeps the estimator from trusting the modal model too much).

The modal coordinates are *estimated*: no sensor measures them, they are reconstructed from
the bus attitude and rate through the model. The estimator is in *current* form [1]_:
with the prior ``x-`` and the steady-state prior covariance ``P`` (DARE of the dual
problem), ``M = P C' (C P C' + R)^-1``::

    x+ = x- + M (y - C x-)            (measurement update at t_k)
    x-_{k+1} = Phi x+ + G0 u_k + G1 u_{k-1} + Ga alpha_k

References
----------
.. [1] G. F. Franklin, J. D. Powell, M. Workman, *Digital Control of Dynamic Systems*,
   3rd ed., 1998, §8.2.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from acs.design.errors import DesignError
from acs.design.riccati import dlqr
from acs.design.synthesis_model import OMEGA, THETA, DesignPlant, SampledPlant
from acs.errors import AcsNumericalError
from acs.model.roles import Role

FloatArray = NDArray[np.float64]

__all__ = ["Estimator", "Gyro", "ProcessNoise", "Sensors", "StarTracker", "design_estimator"]


def _positive(v: float, what: str, *, allow_zero: bool = False) -> float:
    x = float(v)
    if not math.isfinite(x) or x < 0.0 or (x == 0.0 and not allow_zero):
        raise DesignError(f"{what} must be {'>= 0' if allow_zero else '> 0'}, got {v}")
    return x


@dataclass(frozen=True, kw_only=True)
class StarTracker:
    """1-sigma attitude noise per bus axis (rad)."""

    noise: tuple[float, float, float]

    def __post_init__(self) -> None:
        for v in self.noise:
            _positive(v, "star tracker noise")


@dataclass(frozen=True, kw_only=True)
class Gyro:
    """Angle random walk (rad/s^0.5), rate random walk (rad/s^1.5), bias estimation."""

    arw: float
    rrw: float = 0.0
    estimate_bias: bool = False

    def __post_init__(self) -> None:
        _positive(self.arw, "gyro angle random walk")
        _positive(self.rrw, "gyro rate random walk", allow_zero=True)
        if self.estimate_bias and self.rrw == 0.0:
            raise DesignError("gyro bias estimation needs a rate random walk > 0")


@dataclass(frozen=True, kw_only=True)
class Sensors:
    """The sensors a design uses. ``encoders``: hinge name -> 1-sigma noise (rad)."""

    star_tracker: StarTracker
    gyro: Gyro
    encoders: Mapping[str, float] = field(default_factory=dict)

    def measurement_names(self) -> tuple[str, ...]:
        return THETA + OMEGA + tuple(f"{h}_phi" for h in self.encoders)


@dataclass(frozen=True, kw_only=True)
class ProcessNoise:
    """Disturbance torque sigma (N m, per axis) and modal forcing sigma (1/s^2 on modal
    accelerations; 0 = none)."""

    torque: tuple[float, float, float]
    modal: float = 0.0

    def __post_init__(self) -> None:
        for v in self.torque:
            _positive(v, "process noise torque")
        _positive(self.modal, "modal process noise", allow_zero=True)


@dataclass(frozen=True, kw_only=True)
class Estimator:
    """A steady-state Kalman estimator in current form: measurement update
    ``x+ = x- + M (y - C x-)``, time update ``x-' = Phi x+ + G0 u + G1 u_prev + Ga alpha``
    (see the module docstring).

    Attributes
    ----------
    Phi, G0, G1, Ga : arrays
        Estimator model (plant states, then 3 bias states if estimated).
    C : (p, ne)
        Measurement matrix for :attr:`measurement_names`.
    M : (ne, p)
        Filter (measurement-update) gain.
    P : (ne, ne)
        Steady-state prior covariance.
    n_plant : int
        Number of plant states (the first ones of the estimate).
    residual : float
        Relative residual of the DARE.
    """

    Phi: FloatArray
    G0: FloatArray
    G1: FloatArray
    Ga: FloatArray
    C: FloatArray
    M: FloatArray
    P: FloatArray
    Q: FloatArray
    R: FloatArray
    n_plant: int
    state_names: tuple[str, ...]
    measurement_names: tuple[str, ...]
    residual: float

    @property
    def ne(self) -> int:
        return self.Phi.shape[0]

    def poles(self) -> NDArray[Any]:
        """Estimator error poles ``eig(Phi (I - M C))``."""
        return np.linalg.eigvals(self.Phi @ (np.eye(self.ne) - self.M @ self.C))


def design_estimator(
    plant: DesignPlant,
    sampled: SampledPlant,
    *,
    sensors: Sensors,
    noise: ProcessNoise,
) -> Estimator:
    """Design the steady-state Kalman estimator of ``sampled`` for the given sensors.

    Measurements: star tracker (``theta``), gyro (``omega``, noise ``arw / sqrt(dt)``) and
    the hinge encoders of ``sensors``; process noise: the disturbance torque through
    ``Gd`` and, if ``noise.modal > 0``, a modal forcing on every modal rate; with
    ``sensors.gyro.estimate_bias`` three gyro-bias random-walk states are appended. The
    prior covariance ``P`` solves the dual DARE and ``M = P C' (C P C' + R)^-1``.

    Parameters
    ----------
    plant, sampled
        The design plant and its sampled form (the estimator's model).
    sensors
        Sensor noise models (:func:`acs.design.hardware.estimator_sensors`).
    noise
        Process noise: torque sigma (N m) and modal forcing sigma.

    Returns
    -------
    Estimator

    Raises
    ------
    DesignError
        An encoder names no hinge of the plant, or its noise is not > 0.
    AcsNumericalError
        The dual Riccati equation has no stabilising solution.
    """
    n = sampled.n
    names = list(plant.state_names)
    rows, r_diag = [], []
    dt = sampled.dt
    for i, s in enumerate(THETA):
        rows.append(_unit(n, names.index(s)))
        r_diag.append(sensors.star_tracker.noise[i] ** 2)
    sigma_g = sensors.gyro.arw / math.sqrt(dt)
    for s in OMEGA:
        rows.append(_unit(n, names.index(s)))
        r_diag.append(sigma_g**2)
    for h, sig in sensors.encoders.items():
        if h not in plant.hinge_names:
            raise DesignError(f"hinge encoder {h!r}: no such hinge in the design plant")
        rows.append(_unit(n, plant.roles.index(Role.HINGE_ANGLE, h)))
        r_diag.append(_positive(sig, f"hinge encoder {h!r} noise") ** 2)
    C = np.array(rows)
    Q = sampled.Gd @ np.diag(np.square(noise.torque)) @ sampled.Gd.T
    if noise.modal > 0.0:
        # White modal forcing on every modal-rate state, held over the sample: G_q q_sigma.
        idx = plant.indices(Role.MODAL_RATE)
        Bq = np.zeros((n, len(idx)))
        for j, i in enumerate(idx):
            Bq[i, j] = 1.0
        Gq = _held(plant.A, Bq, dt)
        Q = Q + noise.modal**2 * Gq @ Gq.T
    Phi, G0, G1, Ga = sampled.Phi, sampled.G0, sampled.G1, sampled.Ga
    state_names = tuple(names)
    if sensors.gyro.estimate_bias:
        Phi = sla.block_diag(Phi, np.eye(3))
        G0 = np.vstack([G0, np.zeros((3, 3))])
        G1 = np.vstack([G1, np.zeros((3, 3))])
        Ga = np.vstack([Ga, np.zeros((3, 3))])
        Cb = np.zeros((C.shape[0], 3))
        Cb[3:6] = np.eye(3)
        C = np.hstack([C, Cb])
        Q = sla.block_diag(Q, sensors.gyro.rrw**2 * dt * np.eye(3))
        state_names += ("gyro_bias_x", "gyro_bias_y", "gyro_bias_z")
    R = np.diag(r_diag)
    Q = 0.5 * (Q + Q.T)
    try:
        dual = dlqr(Phi.T, C.T, Q, R)
    except AcsNumericalError as exc:
        raise AcsNumericalError(
            f"Kalman estimator: no stabilising Riccati solution (a mode neither observable "
            f"from {list(sensors.measurement_names())} nor stable?): {exc}"
        ) from None
    P = dual.S
    M = np.asarray(np.linalg.solve(C @ P @ C.T + R, C @ P).T, dtype=float)
    return Estimator(
        Phi=Phi,
        G0=G0,
        G1=G1,
        Ga=Ga,
        C=C,
        M=M,
        P=P,
        Q=Q,
        R=R,
        n_plant=n,
        state_names=state_names,
        measurement_names=sensors.measurement_names(),
        residual=dual.residual,
    )


def _unit(n: int, i: int) -> FloatArray:
    e = np.zeros(n)
    e[i] = 1.0
    return e


def _held(A: FloatArray, B: FloatArray, dt: float) -> FloatArray:
    n, m = B.shape
    blk = np.zeros((n + m, n + m))
    blk[:n, :n] = A * dt
    blk[:n, n:] = B * dt
    return sla.expm(blk)[:n, n:]
