"""Linear MPC on the sampled truncated plant, solved by OSQP, as a controller object.

Design (:func:`design_mpc`): the QP of :mod:`acs.design.mpc_qp` is built once, with the
weights of :mod:`acs.design.lqg` (Bryson) and the terminal cost ``P`` = DARE solution, so
that with no active constraint the MPC law equals the LQR law. Its *explicit* unconstrained
equivalent ``du_0 = -K xi0 - K_alpha alpha_ref`` (from the condensed Hessian) together with
the Kalman estimator is a linear discrete compensator (:attr:`MpcDesign.linear_equivalent`),
so margins can be computed for the MPC too.

Each step (:meth:`MpcController.step`):

1. measurement update of the estimator (:mod:`acs.design.kalman`) with the measured
   ``theta``, ``omega`` (and hinge angles), giving ``x+``; ``xi0 = (x+, u_prev)``;
2. the QP vectors (``q``, ``l``, ``u``) for ``xi0``, ``alpha_ref``, ``omega_ref`` and the
   predicted wheel momentum are updated in the OSQP workspace (the matrices never change),
   only the parts that changed (:mod:`acs.design.mpc_update`);
   the solver is warm-started with the previous solution shifted by one step;
3. the first command of the plan, ``u_ff + du_0``, clipped to the torque bounds (the
   solver's own tolerance would otherwise allow violations of order ``eps``);
4. *fallback*, never an exception: if OSQP does not report a solution (primal infeasible
   with hard state bounds, iteration or time limit, numerical trouble, an error), the next
   command of the previous plan is used while one remains, else the explicit gain clipped
   to the bounds. Every step's status goes into :attr:`MpcController.log` and
   :attr:`MpcController.stats`;
5. time update of the estimator with the command actually issued, and of the
   wheel-momentum estimate: measured (``A h_wheels`` from the tachometer signals
   ``wheel<i>_h``) when the design knows the wheel axes and the signals are there, else
   integrated, ``h <- h - dt u`` (body torque is the negative wheel-momentum rate; starts
   at ``initial_momentum`` on :meth:`reset`).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

import control as ct
import numpy as np
import osqp
from numpy.typing import NDArray

from acs.design.errors import DesignError
from acs.design.kalman import Estimator
from acs.design.lqg import LqrWeights, compensator, theta_selector, weights
from acs.design.mpc_qp import (
    CondensedQp,
    MpcModel,
    QpFormulation,
    SparseQp,
    StateBounds,
    build_qp,
)
from acs.design.mpc_update import QpUpdate
from acs.design.riccati import dlqr
from acs.design.synthesis_model import OMEGA, DesignPlant, SampledPlant
from acs.hardware.controller import (
    ALPHA_REF_NAMES,
    OMEGA_REF_NAMES,
    Command,
    DiscreteController,
    Measurement,
)

FloatArray = NDArray[np.float64]

__all__ = ["MpcController", "MpcDesign", "MpcSettings", "MpcStepInfo", "design_mpc"]

_OK = (osqp.SolverStatus.OSQP_SOLVED, osqp.SolverStatus.OSQP_SOLVED_INACCURATE)


@dataclass(frozen=True, kw_only=True)
class MpcSettings:
    """MPC parameters.

    Attributes
    ----------
    horizon : int
        Prediction horizon ``N`` (samples), >= 1.
    torque_max : (3,)
        Hard bound on each body-torque component (N m).
    bounds : StateBounds
        Optional rate/momentum bounds, soft or hard.
    formulation : QpFormulation
        Condensed (default, chosen by the benchmark) or sparse.
    eps_abs, eps_rel : float
        OSQP tolerances (on the normalised QP).
    max_iter : int
        OSQP iteration limit.
    time_limit : float
        OSQP time limit per solve (s, 0 = none).
    polishing : bool
        OSQP solution polishing (exact active-set refinement).
    initial_momentum : (3,)
        Wheel momentum at reset (N m s, bus axes).
    slack_weight, slack_quadratic : float
        Linear and quadratic penalties of the soft constraints (normalised cost).
    """

    horizon: int = 20
    torque_max: tuple[float, float, float] = (0.2, 0.2, 0.2)
    bounds: StateBounds = field(default_factory=StateBounds)
    formulation: QpFormulation = QpFormulation.CONDENSED
    eps_abs: float = 1e-6
    eps_rel: float = 1e-6
    max_iter: int = 4000
    time_limit: float = 0.0
    polishing: bool = False
    initial_momentum: tuple[float, float, float] = (0.0, 0.0, 0.0)
    slack_weight: float = 1.0
    slack_quadratic: float = 1e2

    def __post_init__(self) -> None:
        if isinstance(self.horizon, bool) or not isinstance(self.horizon, int) or self.horizon < 1:
            raise DesignError(f"MPC horizon must be an integer >= 1, got {self.horizon!r}")
        if len(self.torque_max) != 3 or not all(
            math.isfinite(t) and t > 0 for t in self.torque_max
        ):
            raise DesignError(f"MPC torque_max must be 3 numbers > 0, got {self.torque_max}")
        for name in ("eps_abs", "eps_rel"):
            if not getattr(self, name) > 0:
                raise DesignError(f"MPC {name} must be > 0, got {getattr(self, name)}")
        if self.max_iter < 1 or not self.time_limit >= 0:
            raise DesignError("MPC max_iter must be >= 1 and time_limit >= 0")
        if not (self.slack_weight > 0 and self.slack_quadratic >= 0):
            raise DesignError("MPC slack_weight must be > 0 and slack_quadratic >= 0")


@dataclass(frozen=True, kw_only=True)
class MpcDesign:
    """The designed MPC: QP model, explicit gains, linear equivalent, estimator."""

    settings: MpcSettings
    model: MpcModel
    estimator: Estimator
    K: FloatArray  #: (3, na) explicit unconstrained gain on xi = (x, u_prev)
    K_alpha: FloatArray  #: (3, 3) on alpha_ref
    K_lqr: FloatArray  #: (3, na) the LQR gain (equal to K up to rounding)
    J_ff: FloatArray
    linear_equivalent: ct.StateSpace
    n_plant: int
    has_delay: bool
    dt: float
    wheel_axes: FloatArray | None = None  #: (3, n): measured wheel momenta -> bus axes


def design_mpc(
    plant: DesignPlant,
    sampled: SampledPlant,
    estimator: Estimator,
    w: LqrWeights,
    settings: MpcSettings,
    *,
    name: str = "mpc",
    wheel_axes: FloatArray | None = None,
) -> MpcDesign:
    """Build the MPC: the QP model, its explicit unconstrained gain and linear equivalent.

    The state weight ``Q`` and ``R`` come from :func:`acs.design.lqg.weights` (Bryson),
    the terminal cost is the DARE solution of the sampled augmented plant, so that with
    no active constraint the MPC law equals the LQR law (see the module docstring).

    Parameters
    ----------
    plant, sampled
        The design plant and its sampled, delay-augmented form.
    estimator
        The Kalman estimator the controller runs.
    w
        LQR weights; ``integral_time`` must be ``None`` (no integral action in the MPC).
    settings
        Horizon, torque and state bounds, QP formulation and OSQP options.
    name
        Name of the design (its explicit equivalent is ``<name>_explicit``).
    wheel_axes
        (3, n) wheel spin axes, if the controller measures the wheel momenta.

    Returns
    -------
    MpcDesign
        The QP model, the explicit gains ``K``, ``K_alpha``, the LQR gain and the
        linear equivalent (unconstrained law with the estimator).

    Raises
    ------
    DesignError
        ``w.integral_time`` is set.
    """
    if w.integral_time is not None:
        raise DesignError("MPC: integral action is not supported (set no integral_time)")
    Phi, G, _, Ga, names = sampled.augmented()
    na, n = Phi.shape[0], plant.n
    Qx, R = weights(plant, w)
    Q = np.zeros((na, na))
    Q[:n, :n] = Qx
    lq = dlqr(Phi, G, Q, R)
    J = plant.J
    C_omega = np.zeros((3, na))
    for i, s in enumerate(OMEGA):
        C_omega[i, list(plant.state_names).index(s)] = 1.0
    model = MpcModel(
        Phi=Phi,
        G=G,
        Gw=G @ J + Ga,
        Q=Q,
        R=R,
        P=lq.S,
        C_omega=C_omega,
        horizon=settings.horizon,
        dt=sampled.dt,
        torque_max=np.asarray(settings.torque_max, dtype=float),
        bounds=settings.bounds,
        slack_weight=settings.slack_weight,
        slack_quadratic=settings.slack_quadratic,
    )
    K, Ka = CondensedQp(model).explicit_gain()
    nd = na - n
    lin = compensator(
        estimator,
        Kx=K[:, :n],
        Ku=K[:, n:],
        KI=np.zeros((3, 0)),
        dt=sampled.dt,
        C_theta=theta_selector(plant),
        J_ff=J,
        K_alpha=Ka,
        name=f"{name}_explicit",
    )
    return MpcDesign(
        settings=settings,
        model=model,
        estimator=estimator,
        K=K,
        K_alpha=Ka,
        K_lqr=lq.K,
        J_ff=J,
        linear_equivalent=lin,
        n_plant=n,
        has_delay=nd > 0,
        dt=sampled.dt,
        wheel_axes=None if wheel_axes is None else np.asarray(wheel_axes, dtype=float),
    )


@dataclass(frozen=True, kw_only=True, slots=True)
class MpcStepInfo:
    """What happened at one step."""

    t: float
    status: str
    iterations: int
    solve_time: float  #: s (OSQP's own timer)
    slack_max: float  #: largest soft-constraint violation of the plan (0 if none)
    fallback: str | None  #: None, "previous plan" or "explicit gain"


class MpcController(DiscreteController):
    """The MPC as a controller of :mod:`acs.hardware.controller`: each ``step`` updates the
    estimator, solves the QP with OSQP (warm-started) and issues the first command,
    falling back to the previous plan or the explicit gain when the solve fails (the
    steps are listed in the module docstring).

    ``ss`` is ``None`` (the law is nonlinear); :attr:`linear_equivalent` is the
    unconstrained explicit law with the estimator, for linear analysis.
    """

    def __init__(self, design: MpcDesign, *, name: str = "mpc", log_limit: int = 1_000_000):
        super().__init__(dt=design.dt, name=name)
        self.design = design
        self.ss = None
        self.linear_equivalent = design.linear_equivalent
        s = design.settings
        self.qp: CondensedQp | SparseQp = build_qp(design.model, s.formulation)
        self._solver = osqp.OSQP()
        v0 = self.qp.vectors(
            np.zeros(design.model.na), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3)
        )
        opts: dict[str, object] = dict(
            eps_abs=s.eps_abs,
            eps_rel=s.eps_rel,
            max_iter=s.max_iter,
            polishing=s.polishing,
            warm_starting=True,
            verbose=False,
        )
        if s.time_limit > 0:
            opts["time_limit"] = s.time_limit
        self._solver.setup(self.qp.P, v0.q, self.qp.A, v0.l, v0.u, **opts)
        self._update = QpUpdate(self.qp)  # only the vectors that changed go to OSQP
        est = design.estimator
        self._Phi, self._G0, self._G1, self._Ga = est.Phi, est.G0, est.G1, est.Ga
        # time update x = Phi x_post + [G0 G1 Ga] (u, u_prev, alpha): one product, not three
        self._G_all = np.ascontiguousarray(np.hstack([est.G0, est.G1, est.Ga]))
        self._C, self._M = est.C, est.M
        self.measurement_names = est.measurement_names
        self._T = np.asarray(s.torque_max, dtype=float)
        self._log_limit = log_limit
        self._bound_to: tuple[str, ...] | None = None
        self._ff_key: bytes | None = None
        self._u_ff = np.zeros(3)
        self.reset()

    # -- interface ---------------------------------------------------------------------

    def reset(self) -> None:
        d = self.design
        self._x = np.zeros(d.estimator.ne)  # prior estimate
        self._u_prev = np.zeros(3)
        self._h = np.asarray(d.settings.initial_momentum, dtype=float).copy()
        self._plan: NDArray[np.float64] | None = None
        self._plan_age = 0
        self.log: list[MpcStepInfo] = []
        self.stats: Counter[str] = Counter()

    def check_signals(self, measurement: tuple[str, ...], commands: tuple[str, ...]) -> None:
        from acs.errors import AcsInputError

        missing = [n for n in self.measurement_names if n not in measurement]
        if missing:
            raise AcsInputError(
                f"controller {self.name!r}: input(s) {missing} are not measured; available: "
                f"{', '.join(measurement)}"
            )
        self._bind(measurement)

    def _bind(self, names: tuple[str, ...]) -> None:
        self._y_idx = np.array([names.index(n) for n in self.measurement_names], dtype=int)
        self._a_idx = (
            np.array([names.index(n) for n in ALPHA_REF_NAMES], dtype=int)
            if all(n in names for n in ALPHA_REF_NAMES)
            else None
        )
        self._w_idx = (
            np.array([names.index(n) for n in OMEGA_REF_NAMES], dtype=int)
            if all(n in names for n in OMEGA_REF_NAMES)
            else None
        )
        A = self.design.wheel_axes
        wheel_names = [f"wheel{i + 1}_h" for i in range(A.shape[1])] if A is not None else []
        self._h_idx = (
            np.array([names.index(n) for n in wheel_names], dtype=int)
            if wheel_names and all(n in names for n in wheel_names)
            else None
        )
        self._bound_to = names

    def step(self, measurement: Measurement, t: float) -> Command:
        if self._bound_to is not measurement.names:
            self.check_signals(measurement.names, ())
        y = np.asarray(measurement.y, dtype=float)
        alpha = y[self._a_idx] if self._a_idx is not None else np.zeros(3)
        omega_ref = y[self._w_idx] if self._w_idx is not None else np.zeros(3)
        if self._h_idx is not None:
            assert self.design.wheel_axes is not None
            self._h = self.design.wheel_axes @ y[self._h_idx]
        return Command(torque=self.command(y[self._y_idx], alpha, omega_ref, t=t))

    # -- the law -----------------------------------------------------------------------

    def command(
        self, y: FloatArray, alpha: FloatArray, omega_ref: FloatArray, *, t: float = 0.0
    ) -> FloatArray:
        """One step of the law on the measured signals ``y`` (estimator order)."""
        d = self.design
        x_post = self._x + self._M @ (y - self._C @ self._x)
        xi0 = x_post[: d.n_plant]
        if d.has_delay:
            xi0 = np.concatenate([xi0, self._u_prev])
        alpha = np.asarray(alpha, dtype=float)
        u_ff = self._feedforward(alpha)
        u, info = self._solve(xi0, alpha, u_ff, omega_ref, t)
        self._record(info)
        # time update with the command issued
        self._x = self._Phi @ x_post + self._G_all @ np.concatenate((u, self._u_prev, alpha))
        self._u_prev = u
        self._h = self._h - self.dt * u
        return u

    def solve_at(
        self,
        xi0: FloatArray,
        *,
        alpha: FloatArray | None = None,
        omega_ref: FloatArray | None = None,
    ) -> tuple[FloatArray, MpcStepInfo]:
        """The MPC command for a known state ``xi0 = (x, u_prev)`` (no estimator, no log):
        for tests and comparisons with full-state-feedback MPC implementations."""
        a = np.zeros(3) if alpha is None else np.asarray(alpha, dtype=float)
        w = np.zeros(3) if omega_ref is None else np.asarray(omega_ref, dtype=float)
        u_ff = self._feedforward(a)
        return self._solve(np.asarray(xi0, dtype=float), a, u_ff, w, 0.0)

    def _clip(self, u: FloatArray) -> FloatArray:
        """``u`` clipped to the torque bounds (np.clip costs several us on 3 numbers)."""
        return np.minimum(np.maximum(u, -self._T), self._T)

    def _feedforward(self, alpha: FloatArray) -> FloatArray:
        """``u_ff = clip(J_ff alpha)``, recomputed only when ``alpha`` changes."""
        key = alpha.tobytes()
        if key != self._ff_key:
            self._ff_key, self._u_ff = key, self._clip(self.design.J_ff @ alpha)
        return self._u_ff

    def _solve(
        self, xi0: FloatArray, alpha: FloatArray, u_ff: FloatArray, omega_ref: FloatArray, t: float
    ) -> tuple[FloatArray, MpcStepInfo]:
        qp = self.qp
        try:
            changes = self._update.changes(xi0, alpha, u_ff, omega_ref, self._h)
            if changes:
                self._solver.update(**changes)
            if self._plan is not None:
                self._solver.warm_start(x=qp.shifted(self._plan))
            res = self._solver.solve(raise_error=False)
            status = res.info.status_val
            status_txt = str(res.info.status)
            iters, st = int(res.info.iter), float(res.info.solve_time)
            ok = status in _OK and math.isfinite(float(np.sum(res.x)))  # no inf/nan in x
        except Exception as exc:  # noqa: BLE001 - the loop must never raise
            self._update.invalidate()  # the solver's vectors are unknown now
            ok, status_txt, iters, st, res = False, f"error: {exc}", 0, 0.0, None
        if ok:
            assert res is not None
            z = np.asarray(res.x, dtype=float)
            self._plan, self._plan_age = z, 0
            slack = qp.slacks(z)
            u = self._clip(u_ff + qp.first_input(z))
            return u, MpcStepInfo(
                t=t,
                status=status_txt,
                iterations=iters,
                solve_time=st,
                slack_max=float(slack.max()) if slack.size else 0.0,
                fallback=None,
            )
        # Fallback: the previous plan while it lasts, else the explicit gain.
        N = self.design.settings.horizon
        if self._plan is not None and self._plan_age + 1 < N:
            self._plan_age += 1
            self._plan = qp.shifted(self._plan)
            du = qp.first_input(self._plan)
            how = "previous plan"
        else:
            self._plan = None
            du = -self.design.K @ xi0 - self.design.K_alpha @ alpha
            how = "explicit gain"
        u = self._clip(u_ff + du)
        return u, MpcStepInfo(
            t=t,
            status=status_txt,
            iterations=iters,
            solve_time=st,
            slack_max=math.nan,
            fallback=how,
        )

    def _record(self, info: MpcStepInfo) -> None:
        self.stats["steps"] += 1
        self.stats[f"status: {info.status}"] += 1
        if info.fallback:
            self.stats[f"fallback: {info.fallback}"] += 1
        if info.slack_max > 1e-6:
            self.stats["soft constraint violated"] += 1
        if len(self.log) < self._log_limit:
            self.log.append(info)

    def summary(self) -> dict[str, object]:
        """Counts of statuses and fallbacks, solve-time statistics (for reports)."""
        times = np.array([i.solve_time for i in self.log]) if self.log else np.zeros(1)
        return {
            "counts": dict(self.stats),
            "solve_time_median_s": float(np.median(times)),
            "solve_time_max_s": float(np.max(times)),
            "iterations_max": max((i.iterations for i in self.log), default=0),
        }
