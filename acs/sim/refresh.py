"""When the open-loop ETDRK4 integrator refreshes its linear part (:mod:`acs.sim.open_loop`).

ETDRK4 (:mod:`acs.sim.etd`) splits ``x' = f(x)`` into ``L x + N(x)`` with ``L`` the Jacobian
at a recent state; it is 4th order for *any* fixed ``L``. Refreshing ``L`` keeps the explicit
remainder ``N`` non-stiff: when the plant has stiff modes (``h ||L||`` large), a stale ``L``
leaves ``h ||J(x) - L||`` large and the explicit stages inaccurate, so the refresh policy
(:class:`acs.sim.etd.RelinPolicy`: hinge angles or rates moved past thresholds) refreshes
often. A plant whose linear part is *not* stiff at the step (``h ||L||_1 <= stiff_limit``: every
motion of the linearised plant resolved by the step, the regime of a classical Runge-Kutta
method; with ``L = 0`` ETDRK4 is classical RK4) needs the refresh only for accuracy, and
only as far as the Jacobian has actually changed. :class:`NonStiffRefresh` replaces the
thresholds then (the step non-stiff, ``h ||J||_1 <= stiff_limit``, at every refresh):
the linear part is refreshed at the first output sample where

* a threshold is crossed *and* the predicted change of the linear part at the step's scale
  is large, ``h sum_i |x_i - x_lin,i| ||dJ/dx_i||_1 > drift_limit`` over the hinge angles
  and rates (the states the thresholds watch; the sensitivities ``||dJ/dx_i||_1`` by finite
  differences at the run's first linearisation), a first-order bound of ``h ||J(x) - L||_1``;
* or a hinge angle or rate moved more than ``max_factor`` times its threshold (the range of
  that first-order prediction);
* or the attitude turned more than ``d_attitude`` (0.2 rad) since the refresh. The kinematic
  rows of ``J`` follow the attitude; without this criterion the attitude error of the
  hub + panel case (tests/benchmarks/bench_basilisk.py, 1000 s) grew as the step shrank,
  1.2e-11 rad at 10 ms but 1.5e-10 at 2 ms with one linearisation for the whole run (6.5e-12
  with the thresholds' 2160 refreshes at 2.5 ms; 1.3e-11 with this criterion, 164 refreshes).

The default ``drift_limit = 0.01`` leaves a stale part ``h ||J - L||_1 <= 0.01`` to the
explicit 4th-order stages. These are measured choices, not an error bound: the gate is
checked against a fine reference and Basilisk in that benchmark and against scipy's DOP853
in ``tests/sim/test_refresh.py``. A stiff plant (the flexible spacecraft: ``h ||L||_1`` in
the hundreds at the default step) is never gated: its refresh points are those of the
thresholds alone, bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from acs.sim.etd import RelinPolicy


@dataclass(frozen=True, kw_only=True)
class NonStiffRefresh:
    """When a non-stiff linear part is refreshed: a threshold crossing with a predicted
    change ``h ||J(x) - L||_1 > drift_limit``, a move beyond ``max_factor`` times a
    threshold, or an attitude turn beyond ``d_attitude``; applies while ``h ||J||_1 <=
    stiff_limit`` (a stiff plant keeps the thresholds of :class:`acs.sim.etd.RelinPolicy`)."""

    stiff_limit: float = 0.1  #: ``h ||J||_1`` at or below which the step is non-stiff
    drift_limit: float = 0.01  #: predicted ``h ||J(x) - L||_1`` allowed without a refresh
    max_factor: float = 10.0  #: moves beyond this many times the thresholds always refresh
    #: attitude change (rad, about ``2 |q - q_lin|``) beyond which the gate refreshes
    d_attitude: float = 0.2


def _norm1(A: np.ndarray) -> float:
    return float(np.max(np.sum(np.abs(A), axis=0))) if A.size else 0.0


class RefreshGate:
    """The refresh decision of one open-loop run: the thresholds of ``policy``, gated by
    ``gate`` (None: the thresholds alone).

    Call :meth:`linearised` after every refresh (it evaluates the Jacobian: once per refresh
    while the plant is non-stiff, once per run when it is stiff) and :meth:`needed` where a
    refresh may happen.
    """

    def __init__(
        self,
        jac,  # noqa: ANN001 - casadi Function (x, w) -> df/dx
        *,
        h: float,
        angle_idx: np.ndarray,
        rate_idx: np.ndarray,
        policy: RelinPolicy,
        gate: NonStiffRefresh | None,
        quat: slice | None = None,
    ) -> None:
        self._jac, self._h = jac, float(h)
        self._angle_idx, self._rate_idx = angle_idx, rate_idx
        self._idx = np.concatenate([angle_idx, rate_idx]).astype(int)
        self._thresholds = np.concatenate(
            [np.full(angle_idx.size, policy.d_angle), np.full(rate_idx.size, policy.d_rate)]
        )
        self._gate = gate
        self._quat = quat
        self._active = gate is not None  # until a stiff linearisation is seen
        self._sens = np.zeros(self._idx.size)
        self._have_sens = False
        self._last: tuple[np.ndarray, np.ndarray] | None = None  # (x, J(x)) of jacobian()
        self.n_skipped = 0  #: refreshes the thresholds asked for and the gate skipped

    @property
    def active(self) -> bool:
        """The gate applies (the plant was non-stiff at the last refresh)."""
        return self._active

    def jacobian(self, x: np.ndarray, w: np.ndarray) -> np.ndarray:
        """``J(x, w)``, kept for :meth:`linearised` (give it to the integrator as its
        Jacobian: the refresh then costs one evaluation, not two)."""
        J = np.asarray(self._jac(x, w), dtype=float)
        self._last = (np.array(x, dtype=float), J)
        return J

    def linearised(self, x: np.ndarray, w: np.ndarray) -> None:
        """After a refresh at ``x``: the stiffness test and the Jacobian's sensitivities."""
        if not self._active:
            return
        assert self._gate is not None
        if self._last is not None and np.array_equal(self._last[0], x):
            J0 = self._last[1]
        else:
            J0 = np.asarray(self._jac(x, w), dtype=float)
        if self._h * _norm1(J0) > self._gate.stiff_limit:
            self._active = False  # stiff: the thresholds alone from now on
            return
        if self._have_sens:
            return
        self._have_sens = True
        for k, i in enumerate(self._idx):
            d = 1e-6 * max(1.0, abs(float(x[i])))
            xp = np.array(x, dtype=float)
            xp[i] += d
            self._sens[k] = _norm1(np.asarray(self._jac(xp, w), dtype=float) - J0) / d
        self._sens *= self._h

    def needed(self, x: np.ndarray, x_lin: np.ndarray) -> bool:
        """Refresh at ``x``, the linear part having been taken at ``x_lin``?"""
        return self.first_needed(x[None, :], x_lin) == 0

    def first_needed(self, X: np.ndarray, x_lin: np.ndarray) -> int | None:
        """The first row of ``X`` (states, one per row) at which to refresh, or None."""
        moved = X[:, self._idx] - x_lin[self._idx]
        np.abs(moved, out=moved)
        crossed = (moved > self._thresholds).any(axis=1)
        if not self._active:
            return int(crossed.argmax()) if crossed.any() else None
        assert self._gate is not None
        need = (moved > self._gate.max_factor * self._thresholds).any(axis=1)
        if self._quat is not None:
            dq = X[:, self._quat] - x_lin[self._quat]
            need |= np.einsum("ij,ij->i", dq, dq) > (0.5 * self._gate.d_attitude) ** 2
        need |= crossed & (moved @ self._sens > self._gate.drift_limit)
        first = int(need.argmax()) if need.any() else None
        self.n_skipped += int(np.count_nonzero(crossed[: X.shape[0] if first is None else first]))
        return first
