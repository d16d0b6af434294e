"""The per-step OSQP update of the MPC QP with the least work.

Only the vectors of the QP change between steps (:mod:`acs.design.mpc_qp`), and only some of
their parts do:

* condensed: ``q = Fx xi0 + Fa alpha`` (+ constant slack weights). ``Fx xi0`` is the only
  product paid every step; ``Fa alpha`` is recomputed when ``alpha`` changes; the result is
  written into a preallocated vector. Sparse: ``q`` is constant and sent once;
* the bounds ``l, u`` depend on ``u_ff`` (torque box), ``omega_ref`` (rate bounds), ``h0``
  (momentum bounds) and, with rate bounds in the condensed form or always in the sparse
  form, on ``xi0`` and ``alpha``. They are recomputed and sent to OSQP only when one of
  these inputs differs (bit for bit) from the values of the last update.

OSQP keeps the vectors of its last update, so skipping an unchanged one gives the solver
the same problem as sending it again (``tests/design/test_mpc.py`` checks the result
against the full update on every step of a closed loop).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from acs.design.mpc_qp import CondensedQp, SparseQp

FloatArray = NDArray[np.float64]

__all__ = ["QpUpdate"]


class QpUpdate:
    """Which of ``q, l, u`` to send to OSQP this step, and their values.

    Condensed: ``q`` is rewritten every step (``Fa alpha`` only when ``alpha`` changed);
    sparse: ``q`` is sent once. The bounds are recomputed and sent only when one of the
    inputs they depend on differs bit for bit from the last update (see the module docstring).

    Call :meth:`invalidate` whenever the solver's vectors may differ from the last ones
    returned (a new setup, or an update that raised)."""

    def __init__(self, qp: CondensedQp | SparseQp) -> None:
        self.qp = qp
        b = qp.model.bounds
        self._rate = b.rate_max is not None
        self._momentum = b.momentum_max is not None
        self._state_bounds = qp.bounds_depend_on_state()
        self._condensed = isinstance(qp, CondensedQp)
        n_var, n_s = qp.n_var, qp.n_slack
        self._q = np.zeros(n_var)
        self._q[n_var - n_s :] = qp.q_slack
        if isinstance(qp, CondensedQp):
            self._Fx = np.ascontiguousarray(qp.Fx)
            self._Fa = qp.Fa
            self._qx = self._q[: n_var - n_s]  # a view: Fx xi0 + Fa alpha is written here
            self._fa = np.zeros(self._qx.shape)
        self._alpha: bytes | None = None
        self.invalidate()

    def invalidate(self) -> None:
        """Forget what the solver holds: the next :meth:`changes` sends every vector."""
        self._key: bytes | None = None
        self._q_sent = False

    def changes(
        self,
        xi0: FloatArray,
        alpha: FloatArray,
        u_ff: FloatArray,
        omega_ref: FloatArray,
        h0: FloatArray,
    ) -> dict[str, FloatArray]:
        """The keyword arguments of ``OSQP.update`` for this step (possibly empty).

        The returned arrays are reused by the next call: pass them to the solver (which
        copies them) before calling again."""
        out: dict[str, FloatArray] = {}
        if self._condensed:
            a = alpha.tobytes()
            if a != self._alpha:
                self._alpha = a
                self._fa = self._Fa @ alpha
            np.matmul(self._Fx, xi0, out=self._qx)
            self._qx += self._fa
            out["q"] = self._q
        elif not self._q_sent:
            out["q"] = self._q
            self._q_sent = True
        parts = [u_ff]
        if self._rate:
            parts.append(omega_ref)
        if self._momentum:
            parts.append(h0)
        if self._state_bounds:
            parts += [xi0, alpha]
        key = b"".join(np.ascontiguousarray(p, dtype=float).tobytes() for p in parts)
        if key != self._key:
            out["l"], out["u"] = self.qp.bounds(xi0, alpha, u_ff, omega_ref, h0)
            self._key = key
        return out
