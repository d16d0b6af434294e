"""Plant integration between controller samples: one casadi call per interval.

The scheme is the exponential Runge–Kutta method of :mod:`acs.sim.etd` (ETDRK4 by default,
ETD2RK for long runs where ~1e-8 rad is accurate enough): the stiff linear modal dynamics
propagated exactly, the nonlinear remainder to 4th (2nd) order. For closed-loop speed:

* the step's matrices are *inputs* of one casadi ``Function`` built once per run, so
  relinearising costs a Jacobian and the phi-functions (a few milliseconds) and no rebuild
  of the graph;
* a controller interval is one call through casadi's buffer interface (no argument
  conversion): the input ``w`` is given per step (commands held, disturbances sampled at the
  step midpoints), with up to two step sizes when a fractional computational delay splits
  the interval; the interval graph also serves the fused loop (:mod:`acs.verify.fused`).

``SolveIvpIntegrator`` runs the same interface with ``scipy.integrate.solve_ivp`` (reference
and benchmarks).
"""

from __future__ import annotations

import enum
from collections.abc import Hashable
from dataclasses import dataclass

import casadi as ca
import numpy as np

from acs.memo import Memo
from acs.model.attitude import FloatArray
from acs.sim.etd import (
    ETD2RK_MATRICES,
    ETDRK4_MATRICES,
    etd2_constants,
    etd2_step,
    etd_constants,
    etd_step,
)


class IntegrationMethod(enum.Enum):
    """Plant integrator of a run."""

    ETDRK4 = "etdrk4"  #: exponential RK4, one casadi call per interval (default)
    ETD2RK = "etd2rk"  #: exponential RK2 (Cox & Matthews): 2 RHS evaluations per step, faster
    SOLVE_IVP = "solve_ivp"  #: scipy.integrate.solve_ivp per step (reference/cross-check; slow)


@dataclass(frozen=True, kw_only=True)
class Segment:
    """``n`` steps of size ``h`` holding command ``which`` (0: previous, 1: new)."""

    n: int
    h: float
    which: int


def interval_segments(dt: float, delay: float, h_max: float) -> tuple[Segment, ...]:
    """Split one controller interval: ``delay * dt`` with the previous command, then the
    rest with the new one, each in equal steps no longer than ``h_max``."""
    segs = []
    for length, which in ((delay * dt, 0), ((1.0 - delay) * dt, 1)):
        if length <= 1e-12 * dt:
            continue
        n = max(1, int(np.ceil(length / h_max - 1e-9)))
        segs.append(Segment(n=n, h=length / n, which=which))
    return tuple(segs)


#: compiled interval functions of this process, by cache key and owner (:mod:`acs.memo`)
_COMPILED: Memo[tuple[ca.Function, bool]] = Memo("sim.compiled_intervals", maxsize=16)


#: Above this many states the steps of an interval are a chain of calls of the step function
#: instead of a ``mapaccum``: casadi's ``mapaccum`` repeats every non-accumulated input for
#: each step, which at 415 states (200 modes; eight 415 x 415 matrices, 40 steps) costs 9.5 s
#: to build and 4 s at the first call, against 6 ms and 0.19 s for the chain (the same step
#: function on the same numbers: bit-identical states). Smaller models keep the ``mapaccum``
#: (and their compiled code in the cache).
UNROLL_MIN_STATES = 200


def _unrolled(step: ca.Function, x0: ca.MX, W: ca.MX, mats: list[ca.MX]) -> ca.MX:
    """``step`` applied column by column of ``W`` from ``x0``, the matrices passed once:
    the states after every step (what ``step.mapaccum`` returns)."""
    y, cols = x0, []
    for j in range(W.shape[1]):
        y = step(y, W[:, j], *mats)
        cols.append(y)
    return ca.horzcat(*cols)


class IntervalIntegrator:
    """Integrates one controller interval in one casadi call.

    Parameters
    ----------
    f
        ``(x, w) -> x_dot``.
    jac
        ``(x, w) -> df/dx`` as a numpy array (any accuracy; exact is best).
    segments
        From :func:`interval_segments`.
    f_graph
        Code-generable form of ``f``; with ``compile`` the whole interval function is
        generated as C and compiled (:func:`acs.sim.compile.compile_function`, cached on disk
        by source hash). Without a C compiler the casadi graph is used (same results).
    unroll
        The steps as a chain of calls of the step function rather than a ``mapaccum``
        (:data:`UNROLL_MIN_STATES`; bit-identical states). Default: above that many states.
    cache_key, cache_owner
        Content key of ``f_graph`` and ``segments`` (given the ``cache_owner`` object, e.g. the
        plant, matched by identity): the compiled function is then also kept in this
        process (:mod:`acs.memo`; no code generation to look up the disk cache again).
    """

    def __init__(
        self,
        f: ca.Function,
        jac,
        segments: tuple[Segment, ...],
        *,  # noqa: ANN001
        f_graph: ca.Function | None = None,
        compile: bool = False,
        method: IntegrationMethod = IntegrationMethod.ETDRK4,
        cache_key: Hashable | None = None,
        cache_owner: object | None = None,
        unroll: bool | None = None,
    ) -> None:
        if method is IntegrationMethod.ETD2RK:
            self._names, self._step_fn, self._consts_fn = ETD2RK_MATRICES, etd2_step, etd2_constants
        else:
            self._names, self._step_fn, self._consts_fn = ETDRK4_MATRICES, etd_step, etd_constants
        self.method = method
        self.nx = f.size1_in(0)
        self.nw = f.size1_in(1)
        self.jac = jac
        self.segments = segments
        self.n_steps = sum(s.n for s in segments)
        self.h_values = tuple(sorted({round(s.h, 15) for s in segments}))
        self.compiled = False
        #: the steps as a chain of calls, not a mapaccum (default: above UNROLL_MIN_STATES)
        self.unroll = self.nx > UNROLL_MIN_STATES if unroll is None else bool(unroll)
        self._f, self._f_graph = f, f_graph
        if compile and f_graph is not None:

            def build() -> tuple[ca.Function, bool]:
                from acs.sim.compile import compile_function, vector_opt

                return compile_function(self._interval(f_graph), opt=vector_opt())

            if cache_key is None:
                fun, self.compiled = build()
            else:
                # kept only when compiled: without a compiler a later call may have one
                fun, self.compiled = _COMPILED.get(
                    cache_key, build, owner=cache_owner, keep=lambda c: c[1]
                )
        if not self.compiled:
            fun = self._interval(f)
        self.function = fun
        self._bind()
        self.x_lin: FloatArray | None = None
        self.n_relin = 0

    def interval_function(self, *, compiled_form: bool) -> ca.Function:
        """The interval ``(x0, W, *matrices) -> X`` as a casadi graph, for embedding in larger
        functions: around the code-generable RHS (``compiled_form``) or the fast one."""
        f = self._f_graph if compiled_form and self._f_graph is not None else self._f
        return self._interval(f)

    def _interval(self, f: ca.Function) -> ca.Function:
        segments = self.segments
        step = self._step_fn(f, self.nx, self.nw)
        x0 = ca.MX.sym("x0", self.nx)
        W = ca.MX.sym("W", self.nw, self.n_steps)
        consts = {
            h: [ca.MX.sym(f"{k}_{i}", self.nx, self.nx) for k in self._names]
            for i, h in enumerate(self.h_values)
        }
        xs = x0
        cols = []
        j = 0
        for seg in segments:
            mats = consts[round(seg.h, 15)]
            if self.unroll:
                X = _unrolled(step, xs, W[:, j : j + seg.n], mats)
            else:
                F = step.mapaccum(f"etd_{seg.n}", seg.n, [0], [0])
                X = F(xs, W[:, j : j + seg.n], *mats)
            cols.append(X)
            xs = X[:, -1]
            j += seg.n
        args = [x0, W] + [m for h in self.h_values for m in consts[h]]
        steps = "_".join(f"{s.n}x{s.h:.6g}" for s in segments)
        name = f"acs_interval_{self.method.value}_{self.nx}_{self.nw}_{steps}"
        return ca.Function(name.replace(".", "p").replace("-", "m"), args, [ca.horzcat(*cols)])

    def _bind(self) -> None:
        # Persistent buffers (column-major views): W as (n_steps, nw), X as (n_steps, nx).
        self._x0 = np.zeros(self.nx)
        self.W = np.zeros((self.n_steps, self.nw))
        self.X = np.zeros((self.n_steps, self.nx))
        self._mats = [
            np.zeros((self.nx, self.nx), order="F")
            for _ in range(len(self.h_values) * len(self._names))
        ]
        self._buf, self._eval = self.function.buffer()
        self._buf.set_arg(0, memoryview(self._x0))
        self._buf.set_arg(1, memoryview(self.W))
        for i, m in enumerate(self._mats):
            self._buf.set_arg(2 + i, memoryview(m.reshape(-1, order="F")))
        self._buf.set_res(0, memoryview(self.X))

    def relinearise(self, x: FloatArray, w: FloatArray) -> None:
        L = np.asarray(self.jac(x, w), dtype=float)
        i = 0
        for h in self.h_values:
            cons = self._consts_fn(L, h)
            for k in self._names:
                self._mats[i][...] = cons[k]
                i += 1
        self.x_lin = np.array(x, dtype=float)
        self.n_relin += 1

    def advance(self, x: FloatArray) -> FloatArray:
        """Integrate from ``x`` with the inputs in :attr:`W` (row per step); returns the
        states after every step, shape (n_steps, nx) (a view, overwritten by the next call)."""
        self._x0[:] = x
        self._eval()
        return self.X


class SolveIvpIntegrator:
    """Reference integrator with the interface of :class:`IntervalIntegrator`:
    ``scipy.integrate.solve_ivp`` over each step of the interval (inputs held per step), on
    the same right-hand side. ``method``/``rtol``/``atol`` as in scipy; implicit methods get
    the exact Jacobian."""

    def __init__(
        self,
        f: ca.Function,
        jac,
        segments: tuple[Segment, ...],
        *,  # noqa: ANN001
        method: str = "RK45",
        rtol: float = 1e-6,
        atol: float = 1e-9,
    ) -> None:
        self.nx = f.size1_in(0)
        self.nw = f.size1_in(1)
        self.f, self.jac = f, jac
        self.segments = segments
        self.n_steps = sum(s.n for s in segments)
        self.h = np.array([s.h for s in segments for _ in range(s.n)])
        self.method, self.rtol, self.atol = method, rtol, atol
        self.W = np.zeros((self.n_steps, self.nw))
        self.X = np.zeros((self.n_steps, self.nx))
        self.x_lin: FloatArray | None = None
        self.n_relin = 0
        self.n_rhs = 0
        self.compiled = False

    def relinearise(self, x: FloatArray, w: FloatArray) -> None:
        self.x_lin = np.array(x, dtype=float)  # nothing to refresh; keeps the policy quiet

    def advance(self, x: FloatArray) -> FloatArray:
        from scipy.integrate import solve_ivp

        y = np.array(x, dtype=float)
        for j in range(self.n_steps):
            w = self.W[j].copy()

            def rhs(_t: float, z: FloatArray, w: FloatArray = w) -> FloatArray:
                return np.asarray(self.f(z, w)).ravel()

            kw = {}
            if self.method in ("Radau", "BDF", "LSODA"):
                kw["jac"] = lambda _t, z, w=w: np.asarray(self.jac(z, w))
            sol = solve_ivp(
                rhs,
                (0.0, float(self.h[j])),
                y,
                method=self.method,
                rtol=self.rtol,
                atol=self.atol,
                **kw,
            )
            if not sol.success:
                raise FloatingPointError(f"solve_ivp failed: {sol.message}")
            self.n_rhs += sol.nfev
            y = sol.y[:, -1]
            self.X[j] = y
        return self.X
