"""Plant integration between controller samples: ETDRK4 with the exponentials as inputs.

The scheme is the exponential Runge–Kutta method of :mod:`acs.sim.etd` (Cox & Matthews
ETDRK4): ``x' = L x + N(x, w)`` with ``L`` the Jacobian at a recent state, the stiff linear
modal dynamics propagated exactly, ``N = f - L x`` to 4th order. Two things differ from
:class:`acs.sim.etd.ETDRK4`, both for closed-loop speed:

* the matrices ``L, e^{hL}, ...`` are *inputs* of one casadi ``Function`` built once per run,
  so relinearising costs a Jacobian and the phi-functions (:func:`phi_functions_fast`, a
  few milliseconds) and no rebuild of the graph;
* a controller interval is one call through casadi's buffer interface (no argument
  conversion): the input ``w`` is given per step (commands held, disturbances sampled at the
  step midpoints), with up to two step sizes when a fractional computational delay splits
  the interval.

ETD2RK (same family, 2nd order in ``N``, two RHS evaluations per step instead of four) is
offered for long runs where ~1e-8 rad is accurate enough; ``SolveIvpIntegrator`` runs the same
interface with ``scipy.integrate.solve_ivp`` (reference and benchmarks).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import casadi as ca
import numpy as np

from acs.model.attitude import FloatArray

_CONSTS = ("L", "E", "E2", "Q", "F1", "F2", "F3")
_CONSTS2 = ("L", "P1", "P2")  # ETD2RK: L, h phi1(hL), h phi2(hL)


class IntegrationMethod(enum.Enum):
    """Plant integrator of a run."""

    ETDRK4 = "etdrk4"  #: exponential RK4, one casadi call per interval (default)
    ETD2RK = "etd2rk"  #: exponential RK2 (Cox & Matthews): 2 RHS evaluations per step, faster
    SOLVE_IVP = "solve_ivp"  #: scipy.integrate.solve_ivp per step (reference/cross-check; slow)


def _balance(Z: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Diagonal similarity ``D^-1 Z D`` with powers of 2 reducing the 1-norm (Parlett–Reinsch)."""
    import scipy.linalg as sla

    B, (scale, _) = sla.matrix_balance(Z, permute=False, separate=True)
    return B, scale


def phi_functions_fast(Z: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """``e^Z, phi1(Z), phi2(Z), phi3(Z)`` by balancing, Taylor series and squaring.

    ``phi_k(Z) = sum_j Z^j / (j + k)!``. The balanced matrix is scaled by ``2^-s`` to 1-norm
    <= 1/4, where a degree-14 Taylor polynomial of ``phi_3`` is accurate to round-off, then
    ``phi_2, phi_1, e`` follow from ``phi_{k} = I/k! + Z phi_{k+1}`` and the doubling formula
    ``phi_k(2Z) = 2^-k (e^Z phi_k(Z) + sum_{j=1..k} phi_j(Z) / (k-j)!)`` (Skaflestad & Wright,
    Appl. Numer. Math. 59, 2009) undoes the scaling: ~4 matrix products per doubling.
    """
    n = Z.shape[0]
    B, d = _balance(np.asarray(Z, dtype=float))
    norm = float(np.max(np.sum(np.abs(B), axis=0))) if n else 0.0
    s = max(0, int(np.ceil(np.log2(norm / 0.25)))) if norm > 0.25 else 0
    A = B / 2.0**s
    eye = np.eye(n)
    fact = [1.0]
    for j in range(1, 20):
        fact.append(fact[-1] * j)
    m = 14
    P3 = eye / fact[m + 3]
    for j in range(m - 1, -1, -1):
        P3 = eye / fact[j + 3] + A @ P3
    P2 = eye / 2.0 + A @ P3
    P1 = eye + A @ P2
    E = eye + A @ P1
    for _ in range(s):
        E_old, P1_old, P2_old = E, P1, P2
        P3 = (E_old @ P3 + P1_old / 2.0 + P2_old + P3) / 8.0
        P2 = (E_old @ P2_old + P1_old + P2_old) / 4.0
        P1 = (E_old @ P1_old + P1_old) / 2.0
        E = E_old @ E_old
    Dl = d[:, None]
    Dr = 1.0 / d[None, :]
    return E * Dl * Dr, P1 * Dl * Dr, P2 * Dl * Dr, P3 * Dl * Dr


def etd_constants(L: FloatArray, h: float) -> dict[str, FloatArray]:
    """The ETDRK4 matrices for step ``h`` and linear part ``L``."""
    _, P1, P2, P3 = phi_functions_fast(h * L)
    E2, Q1, _, _ = phi_functions_fast(0.5 * h * L)
    # The propagator multiplies the state every step: from scipy's expm, since the
    # scaling-and-squaring error of the doubled one (~1e-13) accumulates into energy drift
    # (see acs/sim/etd.py and tests/model/test_conservation.py).
    import scipy.linalg as sla

    E = sla.expm(h * L)
    return {
        "L": L,
        "E": E,
        "E2": E2,
        "Q": 0.5 * h * Q1,
        "F1": h * (P1 - 3 * P2 + 4 * P3),
        "F2": h * (2 * P2 - 4 * P3),
        "F3": h * (4 * P3 - P2),
    }


def etd2_constants(L: FloatArray, h: float) -> dict[str, FloatArray]:
    """The ETD2RK matrices for step ``h``."""
    _, P1, P2, _ = phi_functions_fast(h * L)
    return {"L": L, "P1": h * P1, "P2": h * P2}


def etd2_step(f: ca.Function, nx: int, nw: int) -> ca.Function:
    """One ETD2RK step (Cox & Matthews 2002, eq. 22)::

    a  = e^{hL} x + h phi1 N(x) = x + h phi1 f(x)          (as h phi1 L = e^{hL} - I)
    x+ = a + h phi2 (N(a) - N(x)) = a + h phi2 (f(a) - f(x) - L (a - x))
    """
    x = ca.MX.sym("x", nx)
    w = ca.MX.sym("w", nw)
    c = {k: ca.MX.sym(k, nx, nx) for k in _CONSTS2}
    fx = f(x, w)
    a = x + ca.mtimes(c["P1"], fx)
    x_next = a + ca.mtimes(c["P2"], f(a, w) - fx - ca.mtimes(c["L"], a - x))
    return ca.Function("etd2_step", [x, w, *c.values()], [x_next])


def etd_step(f: ca.Function, nx: int, nw: int) -> ca.Function:
    """One ETDRK4 step ``(x, w, L, E, E2, Q, F1, F2, F3) -> x+`` as a casadi Function."""
    x = ca.MX.sym("x", nx)
    w = ca.MX.sym("w", nw)
    c = {k: ca.MX.sym(k, nx, nx) for k in _CONSTS}

    def N(y: ca.MX) -> ca.MX:
        return f(y, w) - ca.mtimes(c["L"], y)

    Nu = N(x)
    a = ca.mtimes(c["E2"], x) + ca.mtimes(c["Q"], Nu)
    Na = N(a)
    b = ca.mtimes(c["E2"], x) + ca.mtimes(c["Q"], Na)
    Nb = N(b)
    cc = ca.mtimes(c["E2"], a) + ca.mtimes(c["Q"], 2 * Nb - Nu)
    Nc = N(cc)
    x_next = (
        ca.mtimes(c["E"], x)
        + ca.mtimes(c["F1"], Nu)
        + ca.mtimes(c["F2"], Na + Nb)
        + ca.mtimes(c["F3"], Nc)
    )
    return ca.Function("etd_step", [x, w, *c.values()], [x_next])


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


#: compiled interval functions of this process, by cache key
_COMPILED: dict[object, tuple[ca.Function, bool]] = {}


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
    cache_key
        Hashable identity of ``f_graph`` and ``segments``: the compiled function is then also
        kept in this process (no code generation to look up the disk cache again).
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
        cache_key: object | None = None,
    ) -> None:
        if method is IntegrationMethod.ETD2RK:
            self._names, self._step_fn, self._consts_fn = _CONSTS2, etd2_step, etd2_constants
        else:
            self._names, self._step_fn, self._consts_fn = _CONSTS, etd_step, etd_constants
        self.method = method
        self.nx = f.size1_in(0)
        self.nw = f.size1_in(1)
        self.jac = jac
        self.segments = segments
        self.n_steps = sum(s.n for s in segments)
        self.h_values = tuple(sorted({round(s.h, 15) for s in segments}))
        self.compiled = False
        self._f, self._f_graph = f, f_graph
        if compile and f_graph is not None:
            cached = _COMPILED.get(cache_key) if cache_key is not None else None
            if cached is None:
                from acs.sim.compile import compile_function, vector_opt

                cached = compile_function(self._interval(f_graph), opt=vector_opt())
                if cache_key is not None and cached[1]:
                    if len(_COMPILED) >= 16:
                        _COMPILED.pop(next(iter(_COMPILED)))
                    _COMPILED[cache_key] = cached
            fun, self.compiled = cached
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
            F = step.mapaccum(f"etd_{seg.n}", seg.n, [0], [0])
            X = F(xs, W[:, j : j + seg.n], *consts[round(seg.h, 15)])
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
