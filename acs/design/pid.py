"""PD/PID attitude laws per axis, decoupled by the inertia, with filters; the bandwidth helper.

Control law (bus axes; ``theta``, ``omega`` the attitude and rate errors of the controller
interface, measured by the star tracker and the gyro)::

    a   = -Kp theta - Kd omega - Ki x_I,        x_I' = theta
    T_j = F_j(s) (J_dec a)_j + (J alpha_ref)_j  (feedforward optional, unfiltered)

with diagonal acceleration gains ``Kp = diag(w_n^2)``, ``Kd = diag(2 zeta w_n)``,
``Ki = diag(w_n^3 / r_i)`` (``r_i = integral_ratio``: the integral zero sits about a
factor ``r_i`` below ``w_n``), ``J_dec`` the inertia (``MIMO decoupled``) or its diagonal
(per axis), and ``F_j`` the filter chain of torque axis ``j`` (roll-off, notches). On a rigid
body ``J theta'' = T`` each axis closes ``s^2 + 2 zeta w_n s + w_n^2`` (PD).

The rigid-body loop of one axis, broken at the plant input, is

    L(jw) = (w_n^2 + 2 zeta w_n jw + w_n^3/(r_i jw)) / (jw)^2 * F(jw) * exp(-jw (tau + dt/2))

(the sampler and zero-order hold as half a sample of delay, ``tau`` the computational
delay, ``F`` the *discrete* filter response at ``exp(jw dt)``). :func:`bandwidth_for_phase_margin`
finds the ``w_n`` whose ``L`` has a target phase margin: the filter and delay lags grow with
frequency while the PD lead at crossover is fixed by ``zeta``, so the margin falls
monotonically with ``w_n``.

Discretisation (:func:`pd_compensator`): the gains are static, the integrator is Tustin, and
every filter section is Tustin prewarped at its own frequency (:mod:`acs.design.filters`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import control as ct
import numpy as np
import scipy.optimize as so
from numpy.typing import NDArray

from acs.design.errors import DesignError
from acs.design.filters import FilterChain
from acs.hardware.controller import LinearController

FloatArray = NDArray[np.float64]

THETA = ("theta_x", "theta_y", "theta_z")
OMEGA = ("omega_x", "omega_y", "omega_z")
ALPHA_REF = ("alpha_ref_x", "alpha_ref_y", "alpha_ref_z")
TORQUE = ("T_x", "T_y", "T_z")

__all__ = [
    "PdGains",
    "bandwidth_for_phase_margin",
    "pd_compensator",
    "pd_controller",
    "rigid_loop",
    "rigid_margins",
]


@dataclass(frozen=True, kw_only=True)
class PdGains:
    """Per-axis acceleration gains of the PD/PID law: ``Kp = diag(w_n^2)``,
    ``Kd = diag(2 zeta w_n)``, ``Ki = diag(w_n^3 / r_i)`` (see the module docstring).

    Attributes
    ----------
    omega_n : (3,) float
        Rigid-body natural frequency per axis (rad/s).
    zeta : (3,) float
        Rigid-body damping ratio per axis.
    integral_ratio : float or None
        ``r_i`` (> 1); ``None`` for PD.
    """

    omega_n: tuple[float, float, float]
    zeta: tuple[float, float, float]
    integral_ratio: float | None = None

    def __post_init__(self) -> None:
        for name in ("omega_n", "zeta"):
            v = getattr(self, name)
            if len(v) != 3 or not all(math.isfinite(x) and x > 0 for x in v):
                raise DesignError(f"PD {name} must be 3 numbers > 0, got {v}")
        r = self.integral_ratio
        if r is not None and (not math.isfinite(r) or r <= 1.0):
            raise DesignError(f"integral_ratio must be > 1, got {r}")

    @classmethod
    def uniform(
        cls, *, bandwidth_hz: float, zeta: float, integral_ratio: float | None = None
    ) -> PdGains:
        """The same ``w_n = 2 pi bandwidth_hz`` and ``zeta`` on every axis."""
        if not math.isfinite(bandwidth_hz) or bandwidth_hz <= 0:
            raise DesignError(f"bandwidth_hz must be > 0, got {bandwidth_hz}")
        wn = 2.0 * math.pi * bandwidth_hz
        return cls(omega_n=(wn, wn, wn), zeta=(zeta, zeta, zeta), integral_ratio=integral_ratio)

    @property
    def kp(self) -> FloatArray:
        return np.array(self.omega_n) ** 2

    @property
    def kd(self) -> FloatArray:
        return 2.0 * np.array(self.zeta) * np.array(self.omega_n)

    @property
    def ki(self) -> FloatArray:
        if self.integral_ratio is None:
            return np.zeros(3)
        return np.array(self.omega_n) ** 3 / self.integral_ratio

    def torque_gains(self, J: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(J Kp, J Kd, J Ki)`` (3 x 3): torque per attitude/rate/integral error."""
        J = np.asarray(J, dtype=float)
        return J * self.kp[None, :], J * self.kd[None, :], J * self.ki[None, :]


def rigid_loop(
    freq_hz: FloatArray,
    gains: PdGains,
    axis: int,
    *,
    filters: FilterChain,
    dt: float,
    delay: float,
) -> NDArray[np.complex128]:
    """Rigid-body loop of one axis, broken at the plant input, at ``freq_hz`` (Hz).

    ``L(jw) = (w_n^2 + 2 zeta w_n jw + w_n^3/(r_i jw)) / (jw)^2 * F(e^{jw dt})
    * exp(-jw (delay + dt/2))``, with ``F`` the discrete response of ``filters`` and the
    sampler and hold as half a sample of delay.

    Parameters
    ----------
    freq_hz
        Frequencies (Hz), > 0.
    gains
        The PD/PID gains.
    axis
        Axis index (0, 1, 2 for x, y, z).
    filters
        The filter chain of that torque axis.
    dt, delay
        Sample period and computational delay (s).

    Returns
    -------
    ndarray of complex
        ``L`` at each frequency (same shape as ``freq_hz``).
    """
    f = np.asarray(freq_hz, dtype=float)
    s = 2j * np.pi * f
    wn, z = gains.omega_n[axis], gains.zeta[axis]
    c = wn * wn + 2.0 * z * wn * s
    if gains.integral_ratio is not None:
        c = c + wn**3 / gains.integral_ratio / s
    return c / s**2 * filters.discrete_response(f, dt) * np.exp(-s * (delay + 0.5 * dt))


@dataclass(frozen=True, kw_only=True)
class RigidMargins:
    """Crossover (Hz) and phase margin (deg) of the rigid-body loop of one axis."""

    crossover_hz: float
    phase_margin_deg: float


def rigid_margins(
    gains: PdGains, axis: int, *, filters: FilterChain, dt: float, delay: float
) -> RigidMargins:
    """Gain crossover and phase margin of :func:`rigid_loop` (the first 0 dB crossing
    above ``w_n / 10``; the PD magnitude falls monotonically there)."""
    wn = gains.omega_n[axis]
    nyq = 0.5 / dt

    def logmag(f: float) -> float:
        return float(
            np.log(
                np.abs(rigid_loop(np.array([f]), gains, axis, filters=filters, dt=dt, delay=delay))[
                    0
                ]
            )
        )

    lo = wn / (2 * math.pi) / 10.0
    hi = min(wn / (2 * math.pi) * 10.0, 0.999 * nyq)
    if logmag(lo) <= 0.0 or logmag(hi) >= 0.0:
        raise DesignError(
            f"axis {'xyz'[axis]}: no rigid-body gain crossover between {lo:.3g} and {hi:.3g} Hz "
            f"(bandwidth too close to the Nyquist frequency {nyq:g} Hz?)"
        )
    fc = so.brentq(logmag, lo, hi, xtol=1e-12 * hi, rtol=1e-12)
    L = rigid_loop(np.array([fc]), gains, axis, filters=filters, dt=dt, delay=delay)[0]
    # Phase of L in (-360, 0]: the double integrator contributes -180, the PD lead is < 90.
    ph = math.degrees(np.angle(L))
    pm = 180.0 + ph if ph <= 0.0 else ph - 180.0
    return RigidMargins(crossover_hz=fc, phase_margin_deg=pm)


def bandwidth_for_phase_margin(
    *,
    phase_margin_deg: float,
    zeta: float,
    dt: float,
    delay: float,
    filters: FilterChain | None = None,
    integral_ratio: float | None = None,
) -> tuple[float, RigidMargins]:
    """The largest ``w_n`` (rad/s) whose rigid-body loop has ``phase_margin_deg``.

    Returns ``(w_n, margins)``. Raises :class:`DesignError` if the PD lead cannot reach the
    target even at the lowest bandwidth (``zeta`` too small) or the target is not below 90
    degrees.
    """
    pm_t = float(phase_margin_deg)
    if not 0.0 < pm_t < 90.0:
        raise DesignError(f"target phase margin must be in (0, 90) deg, got {phase_margin_deg}")
    filters = filters or FilterChain()
    nyq = 0.5 / dt

    def pm(wn: float) -> float:
        g = PdGains(omega_n=(wn,) * 3, zeta=(zeta,) * 3, integral_ratio=integral_ratio)
        return rigid_margins(g, 0, filters=filters, dt=dt, delay=delay).phase_margin_deg - pm_t

    w_lo = 2 * math.pi * nyq * 1e-5
    if pm(w_lo) <= 0.0:
        raise DesignError(
            f"a phase margin of {pm_t:g} deg is out of reach with zeta = {zeta:g} (the PD lead "
            f"alone gives {pm(w_lo) + pm_t:.1f} deg); raise zeta or lower the target"
        )
    # Bracket: double w until the margin falls below target or crossover nears Nyquist.
    w_hi = w_lo
    while True:
        w_next = 2.0 * w_hi
        try:
            val = pm(w_next)
        except DesignError:
            val = -1.0
        if val <= 0.0:
            break
        w_hi = w_next
        if w_hi > 2 * math.pi * nyq:
            raise DesignError("phase margin target met up to the Nyquist frequency")
    wn = _bisect(pm, w_hi, 2.0 * w_hi)
    g = PdGains(omega_n=(wn,) * 3, zeta=(zeta,) * 3, integral_ratio=integral_ratio)
    return wn, rigid_margins(g, 0, filters=filters, dt=dt, delay=delay)


def _bisect(fun, lo: float, hi: float) -> float:  # type: ignore[no-untyped-def]
    """Root of a decreasing ``fun`` with ``fun(lo) > 0``; ``fun(hi)`` may raise (-> < 0)."""

    def safe(w: float) -> float:
        try:
            return float(fun(w))
        except DesignError:
            return -1.0

    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if safe(mid) > 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-12 * hi:
            break
    return lo


@dataclass(frozen=True, kw_only=True)
class PdCompensator:
    """A PD/PID + filters compensator: continuous prototype and its discrete form.

    Attributes
    ----------
    gains : PdGains
    J_dec : (3, 3)
        Decoupling inertia.
    J_ff : (3, 3) or None
        Feedforward inertia (``None``: no ``alpha_ref`` input).
    filters : tuple of 3 FilterChain
        Per torque axis.
    continuous : StateSpace
        Inputs ``theta_*, omega_*`` (and ``alpha_ref_*``), outputs ``T_*``.
    discrete : StateSpace
        The same with ``dt`` = sample period: static gains, Tustin integrator, each filter
        section Tustin prewarped at its own frequency.
    """

    gains: PdGains
    J_dec: FloatArray
    J_ff: FloatArray | None
    filters: tuple[FilterChain, FilterChain, FilterChain]
    continuous: ct.StateSpace
    discrete: ct.StateSpace
    dt: float
    notes: tuple[str, ...] = field(default_factory=tuple)


def pd_compensator(
    gains: PdGains,
    *,
    J_dec: FloatArray,
    filters: tuple[FilterChain, FilterChain, FilterChain],
    dt: float,
    J_ff: FloatArray | None = None,
    name: str = "pd",
) -> PdCompensator:
    """Assemble the PD/PID + filters compensator, continuous and discrete.

    ``T = F(J_dec a) + J_ff alpha_ref`` with ``a = -Kp theta - Kd omega - Ki x_I``
    (see the module docstring); inputs ``theta_*, omega_*`` (and ``alpha_ref_*`` when ``J_ff`` is
    given), outputs ``T_*``.

    Raises
    ------
    DesignError
        ``J_dec`` is not 3 x 3.
    """
    J_dec = np.asarray(J_dec, dtype=float)
    if J_dec.shape != (3, 3):
        raise DesignError(f"decoupling inertia must be 3 x 3, got shape {J_dec.shape}")
    cont = _assemble(gains, J_dec, filters, J_ff, dt=None, name=name)
    disc = _assemble(gains, J_dec, filters, J_ff, dt=dt, name=name)
    return PdCompensator(
        gains=gains, J_dec=J_dec, J_ff=J_ff, filters=filters, continuous=cont, discrete=disc, dt=dt
    )


def _assemble(
    gains: PdGains,
    J_dec: FloatArray,
    filters: tuple[FilterChain, ...],
    J_ff: FloatArray | None,
    *,
    dt: float | None,
    name: str,
) -> ct.StateSpace:
    """Static PD (+ integrator) -> J_dec -> per-axis filters, + feedforward."""
    n_in = 6 + (3 if J_ff is not None else 0)
    kp, kd, ki = gains.kp, gains.kd, gains.ki
    integral = gains.integral_ratio is not None
    # Stage 1: v = J_dec a, a = -Kp theta - Kd omega - Ki * integral(theta).
    if integral:
        if dt is None:  # x_I' = theta, y = x_I
            Ai, Bi, Ci, Di = np.zeros((3, 3)), np.eye(3), np.eye(3), np.zeros((3, 3))
        else:  # Tustin: x+ = x + dt theta, y = x + dt/2 theta
            Ai, Bi, Ci, Di = np.eye(3), dt * np.eye(3), np.eye(3), 0.5 * dt * np.eye(3)
        A1 = Ai
        B1 = np.hstack([Bi, np.zeros((3, n_in - 3))])
        C1 = -J_dec @ np.diag(ki) @ Ci
        D1 = np.zeros((3, n_in))
        D1[:, 0:3] = -J_dec @ (np.diag(kp) + np.diag(ki) @ Di)
    else:
        A1, B1, C1 = np.zeros((0, 0)), np.zeros((0, n_in)), np.zeros((3, 0))
        D1 = np.zeros((3, n_in))
        D1[:, 0:3] = -J_dec @ np.diag(kp)
    D1[:, 3:6] = -J_dec @ np.diag(kd)
    # Stage 2: block-diagonal filters on the three torque channels.
    Af, Bf, Cf, Df = _block_diag([f.state_space(dt=dt) for f in filters])
    n1, nf = A1.shape[0], Af.shape[0]
    A = np.block([[A1, np.zeros((n1, nf))], [Bf @ C1, Af]])
    B = np.vstack([B1, Bf @ D1])
    C = np.hstack([Df @ C1, Cf])
    D = Df @ D1
    if J_ff is not None:
        D[:, 6:9] += np.asarray(J_ff, dtype=float)
    inputs = list(THETA + OMEGA + (ALPHA_REF if J_ff is not None else ()))
    return ct.ss(
        A, B, C, D, dt=0 if dt is None else dt, inputs=inputs, outputs=list(TORQUE), name=name
    )


def _block_diag(
    parts: list[tuple[FloatArray, FloatArray, FloatArray, FloatArray]],
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    import scipy.linalg as sla

    A = sla.block_diag(*[p[0] for p in parts]) if parts else np.zeros((0, 0))
    B = sla.block_diag(*[p[1] for p in parts])
    C = sla.block_diag(*[p[2] for p in parts])
    D = sla.block_diag(*[p[3] for p in parts])
    n = A.shape[0]
    return A.reshape(n, n), B.reshape(n, len(parts)), C.reshape(len(parts), n), D


def pd_controller(
    J: FloatArray,
    *,
    bandwidth_hz: float,
    zeta: float,
    dt: float,
    feedforward: bool = False,
    name: str = "pd",
) -> LinearController:
    """The bare PD law of :class:`PdGains` (no filters, no integral) as a
    :class:`~acs.hardware.controller.LinearController`: ``T = -J Kp theta - J Kd omega
    (+ J alpha_ref)`` with ``w_n = 2 pi bandwidth_hz`` and ``zeta`` on every axis (inputs
    ``theta_*, omega_*`` and, with ``feedforward``, ``alpha_ref_*``; outputs ``T_x, T_y,
    T_z``). Static, so it is its own discretisation: the test law of a scenario flown on a
    bare model (``acs verify MODEL``)."""
    if not math.isfinite(dt) or dt <= 0.0:
        raise DesignError(f"controller {name!r}: sample period must be > 0 s, got {dt}")
    J = np.asarray(J, dtype=float)
    Kp, Kd, _ = PdGains.uniform(bandwidth_hz=bandwidth_hz, zeta=zeta).torque_gains(J)
    D = np.hstack([-Kp, -Kd])
    inputs = list(THETA + OMEGA)
    if feedforward:
        D = np.hstack([D, J])
        inputs += list(ALPHA_REF)
    sys = ct.ss(
        np.zeros((0, 0)),
        np.zeros((0, D.shape[1])),
        np.zeros((3, 0)),
        D,
        dt=float(dt),
        inputs=inputs,
        outputs=list(TORQUE),
        name=name,
    )
    return LinearController(sys, name=name)
