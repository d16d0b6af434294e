"""LQG: discrete LQR on the sampled truncated plant + the steady-state Kalman estimator.

Regulator state ``xi = (x, u_prev, x_I)``: the plant states, the previous command when the
computational delay is non-zero (:mod:`acs.design.synthesis_model`), and optionally the attitude
integral ``x_I+ = x_I + dt theta``. Weights (:class:`LqrWeights`), by Bryson's rule:

* ``theta``: ``1/theta_max^2``, ``omega``: ``1/omega_max^2`` per axis;
* flexible coordinates (hinges and modes): ``E / E_max`` with ``E = 1/2 (s' K_ss s +
  s_dot' M_ss s_dot)`` the elastic + kinetic energy of the flexible coordinates (drives
  closed), ``E_max`` in J (``inf``: unweighted);
* integral: ``1/(theta_max T_I)^2`` with ``T_I`` the integral time (s);
* input: ``1/u_max^2`` per axis.

The compensator (loop broken at the plant input, inputs ``theta_*, omega_*`` [, hinge
angles] [, ``alpha_ref_*``], output ``T_*``), in the current-estimator form of
:mod:`acs.design.kalman`, with the estimate ``x-``, ``u_prev`` and ``x_I`` as its states::

    x+  = (I - M C) x- + M y
    u   = -Kx S x+ - Ku u_prev - KI x_I + J alpha_ref
    x-' = Phi x+ + G0 u + G1 u_prev + Ga alpha_ref,  u_prev' = u,  x_I' = x_I + dt C_theta x+

(``S`` selects the plant states of the estimate when gyro biases are estimated.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np
from numpy.typing import NDArray

from acs.design.errors import DesignError
from acs.design.kalman import Estimator
from acs.design.riccati import LqrResult, dlqr
from acs.design.synthesis_model import ALPHA_REF, OMEGA, THETA, TORQUE, DesignPlant, SampledPlant

FloatArray = NDArray[np.float64]

__all__ = [
    "LqrWeights",
    "Regulator",
    "closed_loop_matrix",
    "compensator",
    "design_regulator",
    "lqg_compensator",
    "weights",
]


@dataclass(frozen=True, kw_only=True)
class LqrWeights:
    """The LQR weights as Bryson maxima (weighting rules in the module docstring).

    Attributes
    ----------
    theta_max : (3,)
        Largest acceptable attitude error per axis (rad), > 0.
    omega_max : (3,)
        Largest acceptable rate error per axis (rad/s), > 0.
    torque_max : (3,)
        Largest acceptable body torque per axis (N m), > 0 and finite.
    elastic_energy_max : float
        Largest acceptable elastic + kinetic energy of the flexible coordinates (J);
        ``inf`` = unweighted.
    integral_time : float or None
        Integral time ``T_I`` (s) of the attitude integral; ``None`` = no integral action.
    """

    theta_max: tuple[float, float, float]
    omega_max: tuple[float, float, float]
    torque_max: tuple[float, float, float]
    elastic_energy_max: float = math.inf
    integral_time: float | None = None

    def __post_init__(self) -> None:
        for name in ("theta_max", "omega_max", "torque_max"):
            v = getattr(self, name)
            if len(v) != 3 or not all(x > 0 for x in v):
                raise DesignError(f"LQR {name} must be 3 numbers > 0, got {v}")
        if any(math.isinf(x) for x in self.torque_max):
            raise DesignError("LQR torque_max must be finite (R must be positive definite)")
        if not self.elastic_energy_max > 0:
            raise DesignError(
                f"LQR elastic_energy_max must be > 0 (inf = unweighted), got "
                f"{self.elastic_energy_max}"
            )
        t = self.integral_time
        if t is not None and not (math.isfinite(t) and t > 0):
            raise DesignError(f"LQR integral_time must be > 0 s, got {t}")


def coordinate_indices(plant: DesignPlant) -> tuple[list[int], list[int]]:
    """State indices of the positions ``z = (theta, s)`` and rates ``z_dot``."""
    return plant.roles.positions(), plant.roles.rates()


def weights(plant: DesignPlant, w: LqrWeights) -> tuple[FloatArray, FloatArray]:
    """``(Q_x, R)`` on the plant states by Bryson's rule.

    ``Q_x`` weights ``theta`` by ``1/theta_max^2`` and ``omega`` by ``1/omega_max^2`` per
    axis and, when ``w.elastic_energy_max`` is finite, the flexible positions and rates by
    ``K_ss / (2 E_max)`` and ``M_ss / (2 E_max)`` (so ``x' Q x`` holds ``E / E_max``);
    ``R = diag(1/torque_max^2)``. The integral weight is added by
    :func:`design_regulator`.
    """
    n = plant.n
    Q = np.zeros((n, n))
    names = list(plant.state_names)
    for i in range(3):
        Q[names.index(THETA[i]), names.index(THETA[i])] = 1.0 / w.theta_max[i] ** 2
        Q[names.index(OMEGA[i]), names.index(OMEGA[i])] = 1.0 / w.omega_max[i] ** 2
    if math.isfinite(w.elastic_energy_max):
        pos, vel = coordinate_indices(plant)
        so = plant.second_order
        Kss = 0.5 * (so.K[3:, 3:] + so.K[3:, 3:].T)
        Mss = 0.5 * (so.M[3:, 3:] + so.M[3:, 3:].T)
        p, v = pos[3:], vel[3:]
        Q[np.ix_(p, p)] += 0.5 * Kss / w.elastic_energy_max
        Q[np.ix_(v, v)] += 0.5 * Mss / w.elastic_energy_max
    R = np.diag(1.0 / np.square(w.torque_max))
    return 0.5 * (Q + Q.T), R


@dataclass(frozen=True, kw_only=True)
class Regulator:
    """The discrete LQR on ``xi = (x, u_prev, x_I)``.

    Attributes
    ----------
    lqr : LqrResult
    Kx, Ku, KI : arrays
        Blocks of ``K`` (``Ku``/``KI`` are zero-column when absent).
    Phi, G : arrays
        The augmented model it was designed on.
    Q, R : arrays
        The weights.
    state_names : tuple of str
    """

    lqr: LqrResult
    Kx: FloatArray
    Ku: FloatArray
    KI: FloatArray
    Phi: FloatArray
    G: FloatArray
    Q: FloatArray
    R: FloatArray
    state_names: tuple[str, ...]

    @property
    def K(self) -> FloatArray:
        return self.lqr.K


def augmented_model(
    plant: DesignPlant, sampled: SampledPlant, *, integral: bool
) -> tuple[FloatArray, FloatArray, tuple[str, ...]]:
    """``(Phi, G, names)`` of the regulator state ``xi = (x, u_prev, x_I)``.

    ``u_prev`` is present only with a computational delay (:meth:`SampledPlant.augmented`),
    the attitude integral ``x_I+ = x_I + dt theta`` (states ``theta_int_x..z``) only with
    ``integral``.
    """
    Phi, G, _, _, names = sampled.augmented()
    if integral:
        n = Phi.shape[0]
        C_th = np.zeros((3, n))
        for i, s in enumerate(THETA):
            C_th[i, list(plant.state_names).index(s)] = 1.0
        Phi = np.block([[Phi, np.zeros((n, 3))], [sampled.dt * C_th, np.eye(3)]])
        G = np.vstack([G, np.zeros((3, 3))])
        names = names + ("theta_int_x", "theta_int_y", "theta_int_z")
    return Phi, G, names


def design_regulator(
    plant: DesignPlant, sampled: SampledPlant, w: LqrWeights, *, Q_extra: FloatArray | None = None
) -> Regulator:
    """Discrete LQR with the weights of :func:`weights` on the augmented model."""
    integral = w.integral_time is not None
    Phi, G, names = augmented_model(plant, sampled, integral=integral)
    Qx, R = weights(plant, w)
    n, na = plant.n, Phi.shape[0]
    Q = np.zeros((na, na))
    Q[:n, :n] = Qx
    if integral:
        assert w.integral_time is not None
        Q[na - 3 :, na - 3 :] = np.diag(1.0 / (np.asarray(w.theta_max) * w.integral_time) ** 2)
    if Q_extra is not None:
        Q = Q + Q_extra
    res = dlqr(Phi, G, Q, R)
    K = res.K
    nd = 3 if sampled.has_delay else 0
    return Regulator(
        lqr=res,
        Kx=K[:, :n],
        Ku=K[:, n : n + nd],
        KI=K[:, n + nd :],
        Phi=Phi,
        G=G,
        Q=Q,
        R=R,
        state_names=names,
    )


def compensator(
    est: Estimator,
    *,
    Kx: FloatArray,
    Ku: FloatArray,
    KI: FloatArray,
    dt: float,
    C_theta: FloatArray,
    J_ff: FloatArray | None = None,
    K_alpha: FloatArray | None = None,
    name: str = "lqg",
) -> ct.StateSpace:
    """The LQG compensator in current-estimator form (the equations of the module
    docstring) as a discrete ``StateSpace``, states ``(x-, u_prev, x_I)``.

    ``Kx`` (3 x n), ``Ku`` (3 x 3 with delay, else 3 x 0), ``KI`` (3 x 3 with integral
    action, else 3 x 0) are the blocks of the state-feedback gain; ``K_alpha`` adds
    ``-K_alpha alpha_ref`` to the command (the MPC's explicit law), ``J_ff`` the
    feedforward ``J alpha_ref``.
    """
    ne, npl = est.ne, est.n_plant
    p = est.C.shape[0]
    nd = Ku.shape[1]
    ni = KI.shape[1]
    S = np.hstack([np.eye(npl), np.zeros((npl, ne - npl))])
    Fx = np.eye(ne) - est.M @ est.C
    Fy = est.M
    # u = Cu c + Dy y + Da alpha, c = (x-, u_prev, x_I)
    Cu = np.hstack([-Kx @ S @ Fx, -Ku, -KI])
    Dy = -Kx @ S @ Fy
    Da = np.zeros((3, 3))
    if J_ff is not None:
        Da = Da + np.asarray(J_ff, dtype=float)
    if K_alpha is not None:
        Da = Da - K_alpha
    nc = ne + nd + ni
    # x-' = Phi Fx x- + Phi Fy y + G0 u + G1 u_prev + Ga alpha
    Ac = np.zeros((nc, nc))
    By = np.zeros((nc, p))
    Ba = np.zeros((nc, 3))
    Ac[:ne, :ne] = est.Phi @ Fx
    if nd:
        Ac[:ne, ne : ne + nd] = est.G1
    By[:ne] = est.Phi @ Fy
    Ba[:ne] = est.Ga
    Ac[:ne] += est.G0 @ Cu
    By[:ne] += est.G0 @ Dy
    Ba[:ne] += est.G0 @ Da
    if nd:
        Ac[ne : ne + nd] = Cu
        By[ne : ne + nd] = Dy
        Ba[ne : ne + nd] = Da
    if ni:
        # x_I' = x_I + dt C_theta S x+ = x_I + dt C_theta S (Fx x- + Fy y)
        r = slice(ne + nd, nc)
        Ac[r, :ne] = dt * C_theta @ S @ Fx
        Ac[r, r] = np.eye(ni)
        By[r] = dt * C_theta @ S @ Fy
    use_alpha = J_ff is not None or K_alpha is not None
    B = np.hstack([By, Ba]) if use_alpha else By
    D = np.hstack([Dy, Da]) if use_alpha else Dy
    inputs = list(est.measurement_names) + (list(ALPHA_REF) if use_alpha else [])
    states = (
        [f"{s}_hat" for s in est.state_names]
        + [f"{t}_prev" for t in TORQUE][:nd]
        + ["theta_int_x", "theta_int_y", "theta_int_z"][:ni]
    )
    return ct.ss(Ac, B, Cu, D, dt=dt, inputs=inputs, outputs=list(TORQUE), states=states, name=name)


def theta_selector(plant: DesignPlant) -> FloatArray:
    """``C_theta`` (3 x n): the attitude rows of the plant state."""
    C = np.zeros((3, plant.n))
    for i, s in enumerate(THETA):
        C[i, list(plant.state_names).index(s)] = 1.0
    return C


def closed_loop_matrix(
    sampled: SampledPlant, comp: ct.StateSpace, *, measurement: tuple[str, ...]
) -> FloatArray:
    """State matrix of the sampled truncated plant in feedback with a discrete compensator
    (inputs = the measured plant states named in ``measurement``, output = ``T``).

    States ``(x, u_prev [if delayed], c)``. Used for the Schur check of every design.
    """
    Phi, G0, G1 = sampled.Phi, sampled.G0, sampled.G1
    n = sampled.n
    names = list(sampled.state_names)
    inputs = list(comp.input_labels)
    Cy = np.zeros((len(inputs), n))
    for i, s in enumerate(inputs):
        if s in measurement and s in names:
            Cy[i, names.index(s)] = 1.0
    Ak, Bk, Ck, Dk = (np.asarray(M, dtype=float) for M in (comp.A, comp.B, comp.C, comp.D))
    nk = Ak.shape[0]
    if sampled.has_delay:
        top = np.hstack([Phi + G0 @ Dk @ Cy, G1, G0 @ Ck])
        mid = np.hstack([Dk @ Cy, np.zeros((3, 3)), Ck])
        bot = np.hstack([Bk @ Cy, np.zeros((nk, 3)), Ak])
        return np.vstack([top, mid, bot])
    return np.block([[Phi + G0 @ Dk @ Cy, G0 @ Ck], [Bk @ Cy, Ak]])


def lqg_compensator(
    reg: Regulator,
    est: Estimator,
    *,
    dt: float,
    C_theta: FloatArray,
    J_ff: FloatArray | None = None,
    name: str = "lqg",
) -> ct.StateSpace:
    """:func:`compensator` with the regulator's own gains."""
    return compensator(
        est, Kx=reg.Kx, Ku=reg.Ku, KI=reg.KI, dt=dt, C_theta=C_theta, J_ff=J_ff, name=name
    )
