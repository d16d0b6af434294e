"""The discrete controller a design flies, as plain data for flight software (no I/O).

:func:`export_controller` turns a :class:`~acs.design.controller_design.ControllerDesign` into a
:class:`ControllerExport`: the realisation :mod:`acs.verify` flies and nothing else, plus
the structured form each family was assembled from, so a flight-software team can
implement either and check one against the other.

What ``acs verify`` flies (:meth:`ControllerDesign.new_controller`)
-------------------------------------------------------------------
* PD/PID + roll-off + notches and LQG: a :class:`~acs.hardware.controller.LinearController`
  on :attr:`ControllerDesign.compensator`, i.e. at every sample ``t_k``::

      u_k     = C x_k + D y_k
      x_{k+1} = A x_k + B y_k          (x_0 = 0)

  with ``y`` the measurement vector in :attr:`ControllerExport.inputs` order and ``u`` the
  body torque demand ``T_x, T_y, T_z``. No saturation and no anti-windup: the designs have
  none (the wheels saturate in the actuator model, outside the controller).
* MPC: :class:`~acs.design.mpc.MpcController` (estimator + condensed QP on OSQP, warm
  start, torque clip, fallback); :class:`MpcData` holds its matrices. Its
  :attr:`~ControllerExport.state_space` is the unconstrained linear equivalent, for
  analysis only.

Delay: the controller does not delay anything itself. The command computed from the
measurements of ``t_k`` is applied at ``t_k + delay_s`` and held (zero-order hold) until
``t_{k+1} + delay_s``; the estimator-based laws model the delay by the states ``T_*_prev``
(the command of the previous sample), which the realisation carries.

Structured forms
----------------
* :class:`PdData`: ``a = -kp theta - kd omega - ki x_I`` (per axis, rad/s^2), ``v = J_dec a``,
  ``T_j = F_j(z) v_j + (J_ff alpha_ref)_j``; ``F_j`` the cascade of second-order sections
  ``(b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)`` in flight order (first applied
  first), rows ``[b0, b1, b2, 1, a1, a2]`` (``scipy.signal`` ``sos`` layout).
* :class:`EstimatorData` + gains (LQG, MPC), in the order they are applied at ``t_k``::

      x+ = x- + M (y - C x-)                                  (measurement update)
      u  = -Kx S x+ - Ku u_prev - KI x_I + (J_ff - K_alpha) alpha_ref
      x-' = Phi x+ + G0 u + G1 u_prev + Ga alpha_ref;  u_prev' = u;  x_I' = x_I + dt C_theta S x+
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from acs.design.controller_design import ControllerDesign, PdNotchDetails
from acs.design.lqg import Regulator, theta_selector
from acs.design.mpc import MpcDesign
from acs.design.mpc_qp import CondensedQp, build_qp
from acs.errors import AcsInputError

FloatArray = NDArray[np.float64]

__all__ = [
    "ControllerExport",
    "EstimatorData",
    "MpcData",
    "PdData",
    "Signal",
    "StateSpaceData",
    "export_controller",
    "signal_unit",
]

#: Export format version (bump on an incompatible change of the layout).
FORMAT_VERSION = 1

_UNITS = (
    ("theta_", "rad"),
    ("omega_ref_", "rad/s"),
    ("omega_", "rad/s"),
    ("alpha_ref_", "rad/s^2"),
    ("T_", "N m"),
)


def signal_unit(name: str) -> str:
    """SI unit of a controller-interface signal (:mod:`acs.hardware.controller`)."""
    if name.endswith("_phi"):
        return "rad"
    if name.endswith("_M_e"):
        return "N m"
    if name.startswith("wheel") and name.endswith("_h"):
        return "N m s"
    for prefix, unit in _UNITS:
        if name.startswith(prefix):
            return unit
    raise AcsInputError(f"signal {name!r}: no known unit")


@dataclass(frozen=True, kw_only=True)
class Signal:
    """One controller input or output. ``scale``: engineering value = ``scale`` x the
    value in the C/JSON vector (1: every export is in SI units)."""

    name: str
    unit: str
    scale: float = 1.0


@dataclass(frozen=True, kw_only=True)
class StateSpaceData:
    """``u = C x + D y, x+ = A x + B y`` (shapes ``(n,n) (n,p) (m,n) (m,p)``)."""

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    state_names: tuple[str, ...]


@dataclass(frozen=True, kw_only=True)
class PdData:
    """Structured form of a PD/PID law with its roll-off and notch sections.

    Attributes
    ----------
    kp, kd, ki : (3,) — acceleration gains per axis (1/s^2, 1/s, 1/s^3); ``ki`` zero for PD.
    integral : bool — integral action (Tustin: ``x_I+ = x_I + dt theta``, output
        ``x_I + dt/2 theta``).
    J_dec : (3, 3) — decoupling inertia (kg m^2).
    J_ff : (3, 3) — feedforward inertia on ``alpha_ref`` (zeros: none).
    sos : tuple of 3 arrays (n_j, 6) — sections of torque axis x, y, z in flight order.
    section_labels : tuple of 3 tuples of str.
    """

    kp: FloatArray
    kd: FloatArray
    ki: FloatArray
    integral: bool
    J_dec: FloatArray
    J_ff: FloatArray
    sos: tuple[FloatArray, FloatArray, FloatArray]
    section_labels: tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]


@dataclass(frozen=True, kw_only=True)
class EstimatorData:
    """Structured form of an LQG law: current-form Kalman estimator and state-feedback gains.

    ``S`` (n_plant, ne) selects the plant states of the estimate; ``Ku`` is (3, 0) without
    delay, ``KI`` (3, 0) without integral action.
    """

    M: FloatArray
    C: FloatArray
    Phi: FloatArray
    G0: FloatArray
    G1: FloatArray
    Ga: FloatArray
    S: FloatArray
    Kx: FloatArray
    Ku: FloatArray
    KI: FloatArray
    C_theta: FloatArray
    J_ff: FloatArray
    K_alpha: FloatArray
    state_names: tuple[str, ...]
    measurement_names: tuple[str, ...]


@dataclass(frozen=True, kw_only=True)
class MpcData:
    """The condensed MPC QP as OSQP solves it each sample (:mod:`acs.design.mpc_qp`).

    ``minimise 1/2 z' P z + q' z  s.t.  l <= A z <= u``, ``z = (du_0..du_{N-1}, slacks)``;
    ``P`` and ``A`` never change; per sample ``q = [Fx xi0 + Fa alpha_ref, q_slack]`` and the
    bounds ``l, u`` follow from the row blocks (:attr:`blocks`, in row order) as
    :meth:`CondensedQp.vectors` builds them. ``H`` is the condensed Hessian before the
    normalisation by ``scale`` (``P[:N nu, :N nu] = 2 H / scale``).
    """

    horizon: int
    H: FloatArray
    scale: float
    Fx: FloatArray
    Fa: FloatArray
    P: FloatArray
    A: FloatArray
    q_slack: FloatArray
    blocks: tuple[tuple[str, int], ...]
    Rx: FloatArray
    Ra: FloatArray
    torque_max: FloatArray
    rate_max: FloatArray
    momentum_max: FloatArray
    soft: bool
    eps_abs: float
    eps_rel: float
    max_iter: int
    time_limit_s: float
    K: FloatArray
    K_alpha: FloatArray
    wheel_axes: FloatArray
    initial_momentum: FloatArray
    warm_start: str
    fallback: str


@dataclass(frozen=True, kw_only=True)
class ControllerExport:
    """Everything a flight implementation of one design needs.

    ``state_space`` is the realisation :mod:`acs.verify` flies (the unconstrained linear
    equivalent for an MPC); exactly one of ``pd``, ``estimator`` and ``mpc`` holds the
    structured form of the design's family.
    """

    name: str
    family: str
    dt: float
    delay_s: float
    inputs: tuple[Signal, ...]
    outputs: tuple[Signal, ...]
    state_space: StateSpaceData
    flown: str
    pd: PdData | None = None
    estimator: EstimatorData | None = None
    mpc: MpcData | None = None

    @property
    def delay_samples(self) -> float:
        return self.delay_s / self.dt

    def as_tree(self) -> dict[str, Any]:
        """Nested mapping of str -> float / int / bool / str / list of str / ndarray (the
        layout of the JSON, ``.mat`` and header files, docs/flight-code.md)."""
        tree: dict[str, Any] = {
            "format_version": FORMAT_VERSION,
            "name": self.name,
            "family": self.family,
            "flown": self.flown,
            "sample_time_s": self.dt,
            "delay_s": self.delay_s,
            "delay_samples": self.delay_samples,
            "delay_handling": _DELAY_TEXT,
            "inputs": [s.name for s in self.inputs],
            "input_units": [s.unit for s in self.inputs],
            "input_scale": np.array([s.scale for s in self.inputs]),
            "outputs": [s.name for s in self.outputs],
            "output_units": [s.unit for s in self.outputs],
            "output_scale": np.array([s.scale for s in self.outputs]),
            "state_space": _fields(self.state_space),
        }
        if self.pd is not None:
            pd = _fields(self.pd)
            pd["sos"] = {ax: self.pd.sos[i] for i, ax in enumerate("xyz")}
            pd["section_labels"] = {
                ax: list(self.pd.section_labels[i]) for i, ax in enumerate("xyz")
            }
            tree["pd"] = pd
        if self.estimator is not None:
            tree["estimator"] = _fields(self.estimator)
        if self.mpc is not None:
            mpc = _fields(self.mpc)
            mpc["block_names"] = [b[0] for b in self.mpc.blocks]
            mpc["block_rows"] = [b[1] for b in self.mpc.blocks]
            del mpc["blocks"]
            tree["mpc"] = mpc
        return tree


_DELAY_TEXT = (
    "the command computed from the measurements sampled at t_k is applied at t_k + delay_s "
    "and held until t_(k+1) + delay_s; the controller itself does not delay (the "
    "estimator-based laws model the delay by their states T_*_prev)"
)


def _fields(obj: object) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name in obj.__dataclass_fields__:  # type: ignore[attr-defined]
        v = getattr(obj, name)
        if isinstance(v, tuple) and v and all(isinstance(s, str) for s in v):
            v = list(v)
        elif isinstance(v, tuple) and not v:
            v = []
        out[name] = v
    return out


def _ss(sys: Any) -> StateSpaceData:
    return StateSpaceData(
        A=np.array(sys.A, dtype=float).reshape(sys.nstates, sys.nstates),
        B=np.array(sys.B, dtype=float).reshape(sys.nstates, sys.ninputs),
        C=np.array(sys.C, dtype=float).reshape(sys.noutputs, sys.nstates),
        D=np.array(sys.D, dtype=float).reshape(sys.noutputs, sys.ninputs),
        state_names=tuple(sys.state_labels),
    )


def export_controller(cd: ControllerDesign) -> ControllerExport:
    """The flown discrete controller of ``cd`` and its structured form.

    Parameters
    ----------
    cd : ControllerDesign
        A designed controller (:func:`acs.design.controller_design`).

    Returns
    -------
    ControllerExport
        Its realisation, signals with units, sample period, delay and the structured
        form of its family; no I/O.
    """
    comp = cd.compensator
    inputs = tuple(Signal(name=n, unit=signal_unit(n)) for n in comp.input_labels)
    outputs = tuple(Signal(name=n, unit=signal_unit(n)) for n in comp.output_labels)
    common: dict[str, Any] = dict(
        name=cd.spec.name,
        family=cd.family.value,
        dt=float(cd.dt),
        delay_s=float(cd.spec.sampling.delay),
        inputs=inputs,
        outputs=outputs,
        state_space=_ss(comp),
    )
    d = cd.details
    if isinstance(d, PdNotchDetails):
        return ControllerExport(flown="state_space", pd=_pd(d, cd.dt), **common)
    assert cd.estimator is not None
    if isinstance(d, Regulator):
        spec = cd.spec.controller
        J_ff = cd.plant.J if getattr(spec, "feedforward", False) else np.zeros((3, 3))
        est = _estimator(cd, Kx=d.Kx, Ku=d.Ku, KI=d.KI, J_ff=J_ff, K_alpha=np.zeros((3, 3)))
        return ControllerExport(flown="state_space", estimator=est, **common)
    assert isinstance(d, MpcDesign)
    n = d.n_plant
    est = _estimator(
        cd, Kx=d.K[:, :n], Ku=d.K[:, n:], KI=np.zeros((3, 0)), J_ff=d.J_ff, K_alpha=d.K_alpha
    )
    return ControllerExport(flown="mpc", estimator=est, mpc=_mpc(d), **common)


def _pd(d: PdNotchDetails, dt: float) -> PdData:
    pc = d.compensator
    g = pc.gains
    sos, labels = [], []
    for chain in pc.filters:
        rows, names = [], []
        for bq in chain.biquads():
            db = bq.discretise(dt)
            rows.append([*db.b, *db.a])
            names.append(bq.label)
        sos.append(np.array(rows, dtype=float).reshape(len(rows), 6))
        labels.append(tuple(names))
    return PdData(
        kp=g.kp,
        kd=g.kd,
        ki=g.ki,
        integral=g.integral_ratio is not None,
        J_dec=np.array(pc.J_dec, dtype=float),
        J_ff=np.zeros((3, 3)) if pc.J_ff is None else np.array(pc.J_ff, dtype=float),
        sos=(sos[0], sos[1], sos[2]),
        section_labels=(labels[0], labels[1], labels[2]),
    )


def _estimator(
    cd: ControllerDesign,
    *,
    Kx: FloatArray,
    Ku: FloatArray,
    KI: FloatArray,
    J_ff: FloatArray,
    K_alpha: FloatArray,
) -> EstimatorData:
    est = cd.estimator
    assert est is not None
    ne, npl = est.ne, est.n_plant
    return EstimatorData(
        M=est.M,
        C=est.C,
        Phi=est.Phi,
        G0=est.G0,
        G1=est.G1,
        Ga=est.Ga,
        S=np.hstack([np.eye(npl), np.zeros((npl, ne - npl))]),
        Kx=np.asarray(Kx, dtype=float),
        Ku=np.asarray(Ku, dtype=float).reshape(3, -1),
        KI=np.asarray(KI, dtype=float).reshape(3, -1),
        C_theta=theta_selector(cd.plant),
        J_ff=np.asarray(J_ff, dtype=float),
        K_alpha=np.asarray(K_alpha, dtype=float),
        state_names=tuple(est.state_names),
        measurement_names=tuple(est.measurement_names),
    )


def _bound(v: object) -> FloatArray:
    return np.full(3, math.inf) if v is None else np.asarray(v, dtype=float).reshape(3)


def _mpc(d: MpcDesign) -> MpcData:
    s = d.settings
    qp = build_qp(d.model, s.formulation)
    if not isinstance(qp, CondensedQp):
        raise AcsInputError(
            f"MPC export: only the condensed formulation is exported, the design uses "
            f"{s.formulation.value!r} (controller.mpc.formulation)"
        )
    b = d.model.bounds
    has_rate = b.rate_max is not None
    return MpcData(
        horizon=s.horizon,
        H=qp.H,
        scale=qp.scale,
        Fx=qp.Fx,
        Fa=qp.Fa,
        P=qp.P.toarray(),
        A=qp.A.toarray(),
        q_slack=qp.q_slack,
        blocks=tuple(qp._blocks),
        Rx=qp.Rx if has_rate else np.zeros((0, d.model.na)),
        Ra=qp.Ra if has_rate else np.zeros((0, 3)),
        torque_max=np.asarray(s.torque_max, dtype=float),
        rate_max=_bound(b.rate_max),
        momentum_max=_bound(b.momentum_max),
        soft=bool(b.soft),
        eps_abs=s.eps_abs,
        eps_rel=s.eps_rel,
        max_iter=s.max_iter,
        time_limit_s=s.time_limit,
        K=d.K,
        K_alpha=d.K_alpha,
        wheel_axes=np.zeros((3, 0)) if d.wheel_axes is None else d.wheel_axes,
        initial_momentum=np.asarray(s.initial_momentum, dtype=float),
        warm_start=(
            "primal warm start with the previous solution shifted by one input "
            "(du_1..du_{N-1}, du_{N-1} repeated, slacks kept); none after an explicit-gain fallback"
        ),
        fallback=(
            "if OSQP reports no solution: the next command of the previous plan while one "
            "remains (N - 1 samples), else -K xi0 - K_alpha alpha_ref; always clipped to "
            "+-torque_max after adding u_ff = clip(J_ff alpha_ref)"
        ),
    )
